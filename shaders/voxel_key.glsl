// Voxel keys and the table's probe order (gpu/voxel_map.hpp), shared by every kernel that reads or
// writes the GPU voxel map. A key packs the integer voxel coordinates (21 bits each, biased by
// 2^20) into 63 bits; all ones marks an empty slot. Lookups read keys through slotKey(), which the
// including file defines (storage buffer or texel buffer).
#ifndef THERMOMAP_VOXEL_KEY_GLSL
#define THERMOMAP_VOXEL_KEY_GLSL

const uint kNoSlot = 0xffffffffu;
const int kKeyBias = 1 << 20;
const uvec2 kEmptyKey = uvec2(0xffffffffu);

// A slot with a key holds a voxel when it has points or camera observations (the extra word's
// w): a camera's samples of points the map was not given (ColouriseSettings::insertGeometry off)
// make voxels without points, which keep their samples through growth and streaming like any
// other.
bool voxelPresent(uint points, uint observations) { return points != 0u || observations != 0u; }

uvec2 packKey(ivec3 c) {
  uvec3 b = uvec3(c + ivec3(kKeyBias));
  return uvec2(b.x | (b.y << 21), (b.y >> 11) | (b.z << 10));
}

ivec3 unpackKey(uvec2 k) {
  uvec3 b = uvec3(k.x & 0x1fffffu, (k.x >> 21) | ((k.y & 0x3ffu) << 11), k.y >> 10);
  return ivec3(b) - ivec3(kKeyBias);
}

// A key's home slot. The 2x2x2 voxels of a brick get consecutive home slots (eight times the
// brick's hash plus the voxel's place in the brick), so that a voxel's 26 neighbours lie in 8 runs
// of 8 slots and a scan's points, which hit nearby voxels, share cache lines.
uvec2 brickOf(uvec2 k) { return uvec2(k.x & ~0x200001u, k.y & ~0x400u); }  // lowest bit of x, y, z cleared
uint placeInBrick(uvec2 k) { return (k.x & 1u) | ((k.x >> 20) & 2u) | ((k.y >> 8) & 4u); }
uint hashBrick(uvec2 brick) {
  uint h = (brick.x * 0x9e3779b1u) ^ (brick.y * 0x85ebca77u + 0x165667b1u);
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return h << 3;
}
uint hashKey(uvec2 k) { return hashBrick(brickOf(k)) | placeInBrick(k); }

// The active region's test (voxel_merge.glsl streams out, voxel_outside.comp counts): the voxel's
// centre outside the sphere (centre, radius^2). One function, so that the count and the rehash
// agree voxel for voxel.
bool outsideSphere(uvec2 k, float voxelSize, vec4 centreRadius2) {
  precise vec3 centre = (vec3(unpackKey(k)) + 0.5) * voxelSize;
  precise vec3 d = centre - centreRadius2.xyz;
  precise float d2 = (d.x * d.x + d.y * d.y) + d.z * d.z;
  return !(d2 <= centreRadius2.w);
}

uvec2 slotKey(uint s);  // the key stored in slot s (defined by the includer)

// The slot of key k, or kNoSlot (plain reads: for kernels that run after the insertions).
uint findKey(uvec2 k, uint capacity) {
  uint mask = capacity - 1u;
  uint s = hashKey(k) & mask;
  for (uint probe = 0u; probe < capacity; ++probe) {
    uvec2 other = slotKey(s);
    if (other == k) return s;
    if (other == kEmptyKey) return kNoSlot;
    s = (s + 1u) & mask;
  }
  return kNoSlot;
}

#endif

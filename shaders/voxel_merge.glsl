// Merges voxels from a source table (an old table when growing or streaming out, uploaded host
// records when streaming in) into the map: insert the key, then add sums and take max (or min)
// of the (complemented) extremes, so merging is order-independent. With keepAll == 0 only
// voxels whose centre lies within the sphere (centre, radius) are merged; merged source voxels
// get their point count zeroed, so what keeps a non-zero count afterwards is what was evicted.
#include "voxel_table.glsl"

layout(local_size_x_id = 0) in;

struct MergeParams {
  uvec4 info;           // source count, keepAll, counter slot (new; +1 existing), capacity
  vec4 centreRadius2;   // sphere centre (world), radius^2
  vec4 voxel;           // size, 1/size, -, -
};

layout(std430, binding = 0) readonly buffer SrcSlots { uvec4 srcSlots[]; };  // key lo, hi, first, ~last
layout(std430, binding = 1) buffer SrcGeo { uvec4 srcGeo[]; };
layout(std430, binding = 2) readonly buffer SrcColour { uvec4 srcColour[]; };
layout(std430, binding = 3) readonly buffer SrcTemp { uvec4 srcTemp[]; };
layout(std430, binding = 4) readonly buffer SrcExtra { uvec4 srcExtra[]; };
// binding 5: unused (times travel with the keys)
layout(std430, binding = 14) readonly buffer Params { MergeParams M; };

uvec2 ownerKey(uint ownerId) { return srcSlots[ownerId - 1u].xy; }

void main() {
  for (uint i = gl_GlobalInvocationID.x; i < M.info.x; i += gridStride()) {
    uvec4 slot = srcSlots[i];
    uvec2 k = slot.xy;
    uvec4 g = srcGeo[i];
    if (k == kEmptyKey || g.x == 0u) continue;
    if (M.info.y == 0u) {
      precise vec3 centre = (vec3(unpackKey(k)) + 0.5) * M.voxel.x;
      precise vec3 d = centre - M.centreRadius2.xyz;
      precise float d2 = (d.x * d.x + d.y * d.y) + d.z * d.z;
      if (!(d2 <= M.centreRadius2.w)) {
        atomicAdd(counters[cEvicted], 1u);
        continue;
      }
    }
    bool isNew;
    uint s = insertKey(k, i + 1u, M.info.w, isNew);
    if (s == kNoSlot) {
      atomicAdd(counters[cProbeFail], 1u);
      continue;
    }
    atomicAdd(counters[M.info.z + (isNew ? 0u : 1u)], 1u);
    atomicAdd(geo[s].x, g.x);
    atomicAdd(geo[s].y, g.y);
    atomicAdd(geo[s].z, g.z);
    atomicAdd(geo[s].w, g.w);
    uvec4 c = srcColour[i];
    if (c != uvec4(0u)) {
      atomicAdd(colour[s].x, c.x);
      atomicAdd(colour[s].y, c.y);
      atomicAdd(colour[s].z, c.z);
      atomicAdd(colour[s].w, c.w);
    }
    uvec4 t = srcTemp[i];
    if (t.x != 0u) {
      atomicAdd(temp[s].x, t.x);
      atomicAdd(temp[s].y, t.y);
      ATOMIC_ADD64(temp[s].z, temp[s].w, t.z, t.w);
    }
    uvec4 e = srcExtra[i];
    atomicMax(extra[s].x, e.x);
    atomicMax(extra[s].y, e.y);
    atomicAdd(extra[s].z, e.z);
    atomicAdd(extra[s].w, e.w);
    atomicMin(slots[s].times.x, slot.z);
    atomicMin(slots[s].times.y, slot.w);
    if (M.info.y == 0u) srcGeo[i].x = 0u;
  }
}

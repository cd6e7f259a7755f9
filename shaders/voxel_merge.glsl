// Merges voxels from a source table (an old table when growing or streaming out, uploaded host
// records when streaming in) into the map: insert the key, then add sums and take max (or min)
// of the (complemented) extremes, so merging is order-independent. A voxel is there when it
// holds points or camera observations (a camera's samples of points the map was not given make
// voxels without points: voxelPresent). With keepAll == 0 only voxels whose centre lies within
// the sphere (centre, radius) are merged; merged source voxels get both counts zeroed, so what is
// still present afterwards is what was evicted.
// Streaming out, the voxels that leave (outside the sphere, or finding no slot) are also copied,
// as far as there is room, into Evicted, five 16-byte words each (slot, geometry, colour,
// temperature, extra), their source counts zeroed: the host then reads those alone.
#include "voxel_table.glsl"

layout(local_size_x_id = 0) in;

struct MergeParams {
  uvec4 info;           // source count, keepAll, counter slot (new; +1 existing), capacity
  vec4 centreRadius2;   // sphere centre (world), radius^2
  vec4 voxel;           // size, 1/size, -, -
  uvec4 evict;          // room in Evicted (records), -, -, -
};

// The source's arrays as 32-bit words (the same bytes on either path).
layout(std430, binding = 0) readonly buffer SrcSlots { uvec4 srcSlots[]; };  // key lo, hi, first, ~last
layout(std430, binding = 1) buffer SrcGeo { uvec4 srcGeo[]; };              // points, sums x, y, z
layout(std430, binding = 2) readonly buffer SrcColour { uvec4 srcColour[]; };
layout(std430, binding = 3) readonly buffer SrcTemp { uvec4 srcTemp[]; };
layout(std430, binding = 4) buffer SrcExtra { uvec4 srcExtra[]; };
layout(std430, binding = 5) readonly buffer Params { MergeParams M; };
layout(std430, binding = 13) writeonly buffer Evicted { uvec4 evicted[]; };

// Source voxel i is no longer there (merged, or copied out).
void clearSource(uint i) {
  srcGeo[i].x = 0u;
  srcExtra[i].w = 0u;
}

// Copies source voxel i into Evicted if there is room; its counts then go to zero.
void evict(uint i, uvec4 slot, uvec4 g) {
  uint j = atomicAdd(counters[cEvictListed], 1u);
  if (j >= M.evict.x) return;
  evicted[5u * j] = slot;
  evicted[5u * j + 1u] = g;
  evicted[5u * j + 2u] = srcColour[i];
  evicted[5u * j + 3u] = srcTemp[i];
  evicted[5u * j + 4u] = srcExtra[i];
  clearSource(i);
}

uvec2 ownerKey(uint ownerId) { return srcSlots[ownerId - 1u].xy; }

void main() {
  // Read once: read per voxel, CPU drivers load the parameters lane by lane.
  MergeParams m = M;
  ItemRange iItems = itemRange(m.info.x);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    uvec4 slot = srcSlots[i];
    uvec2 k = slot.xy;
    uvec4 g = srcGeo[i];
    uvec4 e = srcExtra[i];
    if (k == kEmptyKey || !voxelPresent(g.x, e.w)) continue;
    if (m.info.y == 0u) {
      if (outsideSphere(k, m.voxel.x, m.centreRadius2)) {
        atomicAdd(counters[cEvicted], 1u);
        evict(i, slot, g);
        continue;
      }
    }
    bool isNew;
    uint s = insertKey(k, i + 1u, m.info.w, isNew);
    if (s == kNoSlot) {
      atomicAdd(counters[cProbeFail], 1u);
      if (m.info.y == 0u) evict(i, slot, g);
      continue;
    }
    atomicAdd(counters[m.info.z + (isNew ? 0u : 1u)], 1u);
    ADD_GEOMETRY(s, g.x, g.y, g.z, g.w)
    uvec4 c = srcColour[i];
    if (c != uvec4(0u)) {
      ADD_U64(colour[s].rg, c.x, c.y);
      ADD_U64(colour[s].bw, c.z, c.w);
    }
    uvec4 t = srcTemp[i];
    if (t.x != 0u) {
      ADD_U64(temp[s].countSum, t.x, t.y);
      ADD_U64(temp[s].squares, t.z, t.w);
    }
    atomicMax(extra[s].notMin, e.x);
    atomicMax(extra[s].maxT, e.y);
    if (e.w != 0u) ADD_U64(extra[s].hotObs, e.z, e.w);
    atomicMin(slots[s].times.x, slot.z);
    atomicMin(slots[s].times.y, slot.w);
    if (m.info.y == 0u) clearSource(i);
  }
}

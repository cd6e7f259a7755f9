#version 460
// The map's centroid pass, second kernel (voxel_centres.glsl): the listed voxels' normals. The
// table is read through texel buffers: the neighbour lookups are scattered reads, which CPU
// drivers turn into vector gathers there, and into a loop over the lanes from a storage buffer.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(binding = 3) uniform usamplerBuffer slotTexels;      // VoxelTable::slots, one 16-byte texel a slot
layout(binding = 4) uniform usamplerBuffer geometryTexels;  // VoxelTable::geo, one 16-byte texel a slot

#include "voxel_key.glsl"
uvec2 slotKey(uint s) { return texelFetch(slotTexels, int(s)).xy; }
uvec4 slotGeometry(uint s) { return texelFetch(geometryTexels, int(s)); }
#include "voxel_centres.glsl"
// Deferred (withNormals 3): the outputs some camera saw ([0] their count, then their indices;
// gpu::Colouriser::recordVisible). Each voxel is found again by its centroid, as the accumulation
// kernel finds it, in the table as it is now (a scan's points may have grown it since the pass).
layout(std430, binding = 5) readonly buffer Visible { uint visible[]; };

void main() {
  if (pc.withNormals == 3u) {
    ItemRange jItems = itemRange(min(visible[0], pc.maxOut));
    for (uint j = jItems.first; j < jItems.end; j += jItems.step) {
      uint i = visible[1u + j];
      precise vec3 scaled = centres[i].xyz * pc.invVoxelSize;
      ivec3 v = ivec3(floor(scaled));
      uint s = findKey(packKey(v), pc.capacity);
      vec3 n;
      bool has = s != kNoSlot && neighbourhoodNormal(v, offsetOf(slotGeometry(s)), n);
      centres[i].w = has ? encodeCentreNormal(n) : 1.0;
    }
    return;
  }
  ItemRange iItems = itemRange(min(outCount[2], pc.maxOut));
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    uint s = listed[i];
    uvec2 k = slotKey(s);
    uvec4 g = slotGeometry(s);
    vec3 offset = offsetOf(g);
    vec3 n;
    if (neighbourhoodNormal(unpackKey(k), offset, n)) emitCentre(centroidOf(k, g), encodeCentreNormal(n));
    else if (pc.withNormals != 2u) emitCentre(centroidOf(k, g), 1.0);
  }
}

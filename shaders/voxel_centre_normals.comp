#version 460
// The map's centroid pass, second kernel (voxel_centres.glsl): the listed voxels' normals. The
// table is read through texel buffers: the neighbour lookups are scattered reads, which CPU
// drivers turn into vector gathers there, and into a loop over the lanes from a storage buffer.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(binding = 3) uniform usamplerBuffer slotWords;      // VoxelTable::slots, 4 words a slot
layout(binding = 4) uniform usamplerBuffer geometryWords;  // VoxelTable::geo, 4 words a slot

#include "voxel_key.glsl"
uvec2 slotKey(uint s) { return uvec2(texelFetch(slotWords, int(4u * s)).x, texelFetch(slotWords, int(4u * s + 1u)).x); }
uvec4 slotGeometry(uint s) {
  int w = int(4u * s);
  return uvec4(texelFetch(geometryWords, w).x, texelFetch(geometryWords, w + 1).x, texelFetch(geometryWords, w + 2).x,
               texelFetch(geometryWords, w + 3).x);
}
#include "voxel_centres.glsl"

void main() {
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

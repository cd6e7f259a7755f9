#version 460
// The map's centroid pass, first kernel (voxel_centres.glsl): the voxels in the view cone.
#extension GL_GOOGLE_include_directive : require
#include "voxel_table.glsl"
#include "voxel_centres.glsl"

void main() {
  ItemRange sItems = itemRange(pc.capacity);
  for (uint s = sItems.first; s < sItems.end; s += sItems.step) {
    uvec2 k = slotKey(s);
    uvec4 g = slotGeometry(s);
    if (k == kEmptyKey || g.x == 0u) continue;
    if (pc.onlyUnobserved != 0u && colour[s].bw.y != 0u && temp[s].countSum.x != 0u) continue;
    vec3 c = centroidOf(k, g);
    vec3 d = c - pc.apex.xyz;
    float r = length(d);
    if (r > pc.apex.w || dot(d, pc.axis.xyz) < pc.cosHalfAngle * r) continue;
    if (pc.withNormals == 0u) {
      emitCentre(c, 1.0);
    } else if (pc.withNormals == 3u) {
      emitCentre(c, 0.0);  // Deferred: its normal not computed yet
    } else {
      uint i = atomicAdd(outCount[2], 1u);
      if (i < pc.maxOut) listed[i] = s;
      else atomicAdd(outCount[1], 1u);
    }
  }
}

#version 460
// The voxels of the map's table outside the active sphere (gpu::GpuVoxelMap::updateActiveRegion),
// counted before the rehash that would stream them out: it costs a pass over the whole table, and
// waits while few lie out there. The same test as voxel_merge.glsl's (voxel_key.glsl:
// outsideSphere), for the voxels present (voxel_key.glsl: voxelPresent).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Slots { uvec4 slots[]; };  // key (2 words), times
layout(std430, binding = 1) readonly buffer Geo { uvec4 geo[]; };      // x: the voxel's points
layout(std430, binding = 2) buffer Outside { uint outside; };
layout(std430, binding = 3) readonly buffer Extra { uvec4 extra[]; };  // w: camera observations
layout(push_constant) uniform Push {
  vec4 centreRadius2;  // sphere centre (world), radius^2
  uint capacity;
  float voxelSize;
} pc;

#include "voxel_key.glsl"
uvec2 slotKey(uint s) { return slots[s].xy; }

shared uint s_outside;

void main() {
  if (gl_LocalInvocationIndex == 0u) s_outside = 0u;
  barrier();
  uint n = 0u;
  ItemRange sItems = itemRange(pc.capacity);
  for (uint s = sItems.first; s < sItems.end; s += sItems.step) {
    uvec2 k = slotKey(s);
    if (k == kEmptyKey || !voxelPresent(geo[s].x, extra[s].w)) continue;
    if (outsideSphere(k, pc.voxelSize, pc.centreRadius2)) ++n;
  }
  if (n != 0u) atomicAdd(s_outside, n);
  barrier();
  if (gl_LocalInvocationIndex == 0u && s_outside != 0u) atomicAdd(outside, s_outside);
}

#version 460
// Fusion stage 5c: drop regions below the minimum area; number the rest 1..n in the order of
// their root pixel (deterministic, whatever order the slots were taken in).
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) buffer Regions { Region regions[]; };
layout(std430, binding = 2) buffer State { Threshold state; };

shared uint s_kept;
shared uint s_components;

void main() {
  uint n = min(state.raw_regions, params.sizes.y);
  uint minArea = max(params.sizes.x, 1u);
  if (gl_LocalInvocationIndex == 0u) {
    s_kept = 0u;
    s_components = 0u;
  }
  barrier();
  for (uint i = gl_LocalInvocationIndex; i < n; i += gl_WorkGroupSize.x) {
    uint area = regions[i].area;
    if (area > 0u) atomicAdd(s_components, 1u);
    if (area < minArea) {
      regions[i].id = 0u;
      continue;
    }
    uint rank = 1u;
    uint root = regions[i].root;
    for (uint j = 0u; j < n; ++j)
      if (regions[j].area >= minArea && regions[j].root < root) ++rank;
    regions[i].id = rank;
    atomicAdd(s_kept, 1u);
  }
  barrier();
  if (gl_LocalInvocationIndex == 0u) {
    state.region_count = s_kept;
    state.slots = n;
    state.raw_regions = s_components + state.region_overflow;  // components, not slots taken
  }
}

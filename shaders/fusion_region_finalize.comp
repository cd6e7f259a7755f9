#version 460
// Fusion stage 5d: drop regions below the minimum area; number the rest 1..n in the order of
// their root pixel (deterministic, whatever order the slots were taken in).
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) buffer Regions { Region regions[]; };
layout(std430, binding = 2) buffer State { Threshold state; };

shared uint s_kept;

void main() {
  uint n = min(state.raw_regions, params.sizes.y);
  uint minArea = params.sizes.x;
  if (gl_LocalInvocationIndex == 0u) s_kept = 0u;
  barrier();
  for (uint i = gl_LocalInvocationIndex; i < n; i += gl_WorkGroupSize.x) {
    if (regions[i].area < minArea) {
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
  if (gl_LocalInvocationIndex == 0u) state.region_count = s_kept;
}

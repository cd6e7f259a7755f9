#version 460
// Fusion stage 5b: every hot pixel points straight at its root; every root gets a region slot
// (up to max_regions; the rest are counted as overflow and stay unlabelled).
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) coherent buffer Labels { uint labels[]; };
layout(std430, binding = 2) writeonly buffer RegionOf { uint region_of[]; };
layout(std430, binding = 3) writeonly buffer Regions { Region regions[]; };
layout(std430, binding = 4) buffer State { Threshold state; };
#include "fusion_cc.glsl"

void main() {
  uint total = params.visible.size.x * params.visible.size.y;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    if (labels[p] == kNoLabel) continue;
    uint root = findRoot(p);
    labels[p] = root;
    if (root != p) continue;
    uint slot = atomicAdd(state.raw_regions, 1u);
    if (slot < params.sizes.y) {
      region_of[p] = slot;
      regions[slot] = Region(0u, 0xffffffffu, 0xffffffffu, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, p, 0u, 0u);
    } else {
      region_of[p] = kNoLabel;
      atomicAdd(state.region_overflow, 1u);
    }
  }
}

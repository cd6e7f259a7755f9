#version 460
// Fusion stage 5a: unite every hot pixel with its hot neighbours to the left, upper left, above
// and upper right (together with the symmetric pairs this covers 8-connectivity). Visits only
// the hot pixel list of stage 4.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) buffer Labels { uint labels[]; };
layout(std430, binding = 2) readonly buffer HotList { uint hot_list[]; };
layout(std430, binding = 3) readonly buffer State { Threshold state; };
#include "fusion_cc.glsl"

void main() {
  uint w = params.visible.size.x;
  uint n = state.hot_pixels;
  ItemRange iItems = itemRange(n);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    uint p = hot_list[i];
    uint y = p / w, x = p - y * w;
    if (x > 0u && labels[p - 1u] != kNoLabel) unite(p, p - 1u);
    if (y > 0u) {
      uint up = p - w;
      if (x > 0u && labels[up - 1u] != kNoLabel) unite(p, up - 1u);
      if (labels[up] != kNoLabel) unite(p, up);
      if (x + 1u < w && labels[up + 1u] != kNoLabel) unite(p, up + 1u);
    }
  }
}

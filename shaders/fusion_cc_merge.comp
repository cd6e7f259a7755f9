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
layout(std430, binding = 4) readonly buffer Smoothed { float smoothed[]; };
#include "fusion_cc.glsl"

// A neighbour's label is valid only where it is hot (the mask pass writes hot pixels' labels
// alone); its hotness is the mask's own test (invalid pixels hold 0, never above the threshold).
bool hotAt(uint p, float threshold) { return smoothed[p] > threshold; }

void main() {
  uint w = params.visible.size.x;
  uint n = state.hot_pixels;
  float threshold = state.t_adaptive_smoothed;
  ItemRange iItems = itemRange(n);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    uint p = hot_list[i];
    uint y = p / w, x = p - y * w;
    // Only the links the other pixels' own links do not already make: with the pixel above hot,
    // the upper left and upper right are its left and right neighbours (their own links join
    // them to it); with the left pixel hot, the upper left is its upper neighbour.
    bool left = x > 0u && hotAt(p - 1u, threshold);
    if (left) unite(p, p - 1u);
    if (y > 0u) {
      uint up = p - w;
      if (hotAt(up, threshold)) {
        unite(p, up);
      } else {
        if (!left && x > 0u && hotAt(up - 1u, threshold)) unite(p, up - 1u);
        if (x + 1u < w && hotAt(up + 1u, threshold)) unite(p, up + 1u);
      }
    }
  }
}

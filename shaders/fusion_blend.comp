#version 460
// Fusion stage 6b: the blend's hot pixels. The mask pass (fusion_mask.comp, stage 4) blended
// every pixel as if it lay outside the kept hot regions (w_base, or w_global), since the regions
// are not known yet, and the host cleared the hot labels; here the hot pixels of kept regions get
// their region id and, with per-pixel weights, I_fused = w_hot I_thermal + (1 - w_hot) I_visible
// (the visible pixel sampled again, fusion_visible.glsl). Visits only the hot pixel list.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
#define VISIBLE_TEXELS_BINDING 1
#include "fusion_visible.glsl"
layout(std430, binding = 2) readonly buffer Smoothed { float smoothed[]; };
layout(std430, binding = 3) readonly buffer Labels { uint labels[]; };  // roots (fusion_region_stats)
layout(std430, binding = 4) readonly buffer RegionOf { uint region_of[]; };
layout(std430, binding = 5) readonly buffer Regions { Region regions[]; };
layout(std430, binding = 6) readonly buffer Lut { uint lut[]; };
layout(std430, binding = 7) buffer Fused { uint fused[]; };
layout(std430, binding = 8) buffer HotLabel { uint hot_label[]; };
layout(std430, binding = 9) readonly buffer HotList { uint hot_list[]; };
layout(std430, binding = 10) readonly buffer State { Threshold state; };

void main() {
  // Read once: the stores below could alias the parameter buffer as far as the compiler knows.
  bool perPixel = params.mode.z == 1u;
  float wHot = params.blend.x;
  uint maxRegions = params.sizes.y;
  uvec2 vsize = params.visible.size.xy;
  bool geometric = params.mode.w != 0u;
  loadVisibleLens();
  ItemRange items = itemRange(state.hot_pixels);
  for (uint i = items.first; i < items.end; i += items.step) {
    uint p = hot_list[i];
    uint r = region_of[labels[p]];
    if (r >= maxRegions) continue;  // no slot (kNoLabel, kOverflow): outside every kept region
    uint id = regions[r].id;
    if (id == 0u) continue;  // dropped by the area filter: as blended
    hot_label[p] = id;
    if (!perPixel) continue;
    uint y = p / vsize.x;
    uint visible = visibleUndistorted(p, uvec2(p - y * vsize.x, y), vsize, geometric);
    fused[p] = blendPixel(visible, lut[colourLevel(smoothed[p])], wHot);  // hot pixels are valid
  }
}

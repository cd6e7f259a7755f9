#version 460
// Fusion stage 6: the paper's blend I_fused = w I_thermal + (1 - w) I_visible, where I_thermal is
// the colour-mapped smoothed normalised temperature and w is global or per pixel (w_hot inside
// kept hot regions, w_base elsewhere); pixels without thermal data keep the visible colour. Also
// writes the hot label image (region id, 0 outside kept regions) for the colouriser.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Rgb { uint rgb[]; };
layout(std430, binding = 2) readonly buffer Smoothed { float smoothed[]; };
layout(std430, binding = 3) readonly buffer T { float t[]; };
layout(std430, binding = 4) readonly buffer Labels { uint labels[]; };
layout(std430, binding = 5) readonly buffer RegionOf { uint region_of[]; };
layout(std430, binding = 6) readonly buffer Regions { Region regions[]; };
layout(std430, binding = 7) readonly buffer Lut { uint lut[]; };
layout(std430, binding = 8) writeonly buffer Fused { uint fused[]; };
layout(std430, binding = 9) writeonly buffer HotLabel { uint hot_label[]; };

void main() {
  uint total = params.visible.size.x * params.visible.size.y;
  // Read once: the stores below could alias the parameter buffer as far as the compiler knows.
  bool perPixel = params.mode.z == 1u;
  vec3 weights = params.blend.xyz;
  ItemRange pItems = itemRange(total);
  for (uint p = pItems.first; p < pItems.end; p += pItems.step) {
    uint id = 0u;
    uint root = labels[p];
    if (root != kNoLabel) {
      uint r = region_of[root];
      if (r != kNoLabel) id = regions[r].id;
    }
    hot_label[p] = id;
    uint visible = rgb[p];
    if (!isFiniteBits(t[p])) {
      fused[p] = visible;
      continue;
    }
    uint level = uint(roundEven(clamp(smoothed[p], 0.0, 1.0) * 255.0));
    vec3 thermal = unpackRgb(lut[level]);
    float w = perPixel ? (id != 0u ? weights.x : weights.y) : weights.z;
    precise float wv = 1.0 - w;
    precise vec3 c = thermal * w + unpackRgb(visible) * wv;
    fused[p] = packRgba(c);
  }
}

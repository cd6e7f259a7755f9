#version 460
// Fusion stage 4: normalised temperature clip((T - T_min) / (T_max - T_min), 0, 1), its temporal
// smoothing (the state holds the previous smoothed image), the hot mask (smoothed value above the
// smoothed threshold), the initial connected-component labels (a hot pixel's own index; only hot
// pixels are written) and the list of hot pixels, so that the labelling stages visit only those.
// One global atomic per hot pixel: on lavapipe that is far cheaper than the barriers a per-group
// append would need (measured).
// With kBlend (FusionConfig::blend) the same pass also writes the blend (stage 6) of every pixel
// as if it lay outside the kept hot regions; the regions are not known yet, and fusion_blend.comp
// corrects their few hot pixels afterwards (the host clears the hot labels). On lavapipe every
// full-image buffer a pass reads or writes costs about 1.3 ms at 1280x1024: a blend pass of its
// own read the smoothed and registered temperatures and the labels back.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer T { vec4 t[]; };
layout(std430, binding = 2) buffer State { Threshold state; };
layout(std430, binding = 3) buffer Smoothed { vec4 smoothed[]; };
// Written at hot pixels only: the labelling stages read the labels of hot pixels alone (and test
// a neighbour's hotness on the smoothed image), so the rest keeps stale values.
layout(std430, binding = 4) writeonly buffer Labels { uint labels[]; };
layout(std430, binding = 5) writeonly buffer HotList { uint hot_list[]; };
layout(binding = 6) uniform usamplerBuffer lutTexels;  // the colour map (Access::ReadTexels)
layout(std430, binding = 7) writeonly buffer Fused { uvec4 fused[]; };
#define VISIBLE_TEXELS_BINDING 8
#include "fusion_visible.glsl"
layout(push_constant) uniform Push { uint reset; } pc;
layout(constant_id = 1) const bool kBlend = false;

// Pixels without thermal data keep the visible colour.
uint fusedPixel(uint visiblePixel, float s, float v, float w) {
  if (!isFiniteBits(v)) return visiblePixel;
  return blendPixel(visiblePixel, texelFetch(lutTexels, int(colourLevel(s))).x, w);
}

float maskPixel(uint p, uint total, float v, float previous, float tmin, float range, float alpha, float threshold) {
  bool valid = p < total && isFiniteBits(v);
  float norm = 0.0;
  if (valid && range > 0.0) {
    precise float x = (v - tmin) / range;
    norm = clamp(x, 0.0, 1.0);
  }
  precise float blended = alpha * norm + (1.0 - alpha) * previous;
  float s = valid ? (pc.reset != 0u ? norm : blended) : 0.0;
  bool hot = valid && s > threshold;
  if (hot) {
    labels[p] = p;
    hot_list[atomicAdd(state.hot_pixels, 1u)] = p;
  }
  return s;
}

void main() {
  uint total = params.visible.size.x * params.visible.size.y;
  float tmin = state.t_min, range = state.t_max - state.t_min, alpha = params.threshold.y;
  float threshold = state.t_adaptive_smoothed;
  // Read once: the stores below could alias the parameter buffer as far as the compiler knows.
  float w = params.mode.z == 1u ? params.blend.y : params.blend.z;
  uvec2 vsize = params.visible.size.xy;
  bool geometric = params.mode.w != 0u;
  loadVisibleLens();
  uint quads = (total + 3u) / 4u;
  // Four pixels per invocation, each buffer read or written once per quad (the visible-grid
  // buffers hold a multiple of 4 pixels).
  ItemRange qItems = itemRange(quads);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    vec4 v = t[q], previous = smoothed[q], s;
    uint p = 4u * q;
    s.x = maskPixel(p, total, v.x, previous.x, tmin, range, alpha, threshold);
    s.y = maskPixel(p + 1u, total, v.y, previous.y, tmin, range, alpha, threshold);
    s.z = maskPixel(p + 2u, total, v.z, previous.z, tmin, range, alpha, threshold);
    s.w = maskPixel(p + 3u, total, v.w, previous.w, tmin, range, alpha, threshold);
    smoothed[q] = s;
    if (kBlend) {
      uvec4 rgb = visibleUndistortedQuad(p, vsize, geometric);
      fused[q] = uvec4(fusedPixel(rgb.x, s.x, v.x, w), fusedPixel(rgb.y, s.y, v.y, w), fusedPixel(rgb.z, s.z, v.z, w),
                       fusedPixel(rgb.w, s.w, v.w, w));
    }
  }
}

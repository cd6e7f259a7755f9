#version 460
// Fusion stage 4: normalised temperature clip((T - T_min) / (T_max - T_min), 0, 1), its temporal
// smoothing (the state holds the previous smoothed image), the hot mask (smoothed value above the
// smoothed threshold), the initial connected-component labels (own index, or none) and the list
// of hot pixels, so that the labelling stages visit only those. One global atomic per hot pixel:
// on lavapipe that is far cheaper than the barriers a per-group append would need (measured).
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer T { vec4 t[]; };
layout(std430, binding = 2) buffer State { Threshold state; };
layout(std430, binding = 3) buffer Smoothed { vec4 smoothed[]; };
layout(std430, binding = 4) writeonly buffer Labels { uvec4 labels[]; };
layout(std430, binding = 5) writeonly buffer HotList { uint hot_list[]; };
layout(push_constant) uniform Push { uint reset; } pc;

float maskPixel(uint p, uint total, float v, float previous, float tmin, float range, float alpha, float threshold,
                out uint label) {
  bool valid = p < total && isFiniteBits(v);
  float norm = 0.0;
  if (valid && range > 0.0) {
    precise float x = (v - tmin) / range;
    norm = clamp(x, 0.0, 1.0);
  }
  precise float blended = alpha * norm + (1.0 - alpha) * previous;
  float s = valid ? (pc.reset != 0u ? norm : blended) : 0.0;
  bool hot = valid && s > threshold;
  label = hot ? p : kNoLabel;
  if (hot) hot_list[atomicAdd(state.hot_pixels, 1u)] = p;
  return s;
}

void main() {
  uint total = params.visible.size.x * params.visible.size.y;
  float tmin = state.t_min, range = state.t_max - state.t_min, alpha = params.threshold.y;
  float threshold = state.t_adaptive_smoothed;
  uint quads = (total + 3u) / 4u;
  // Four pixels per invocation, each buffer read or written once per quad (the visible-grid
  // buffers hold a multiple of 4 pixels).
  ItemRange qItems = itemRange(quads);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    vec4 v = t[q], previous = smoothed[q], s;
    uvec4 label;
    uint p = 4u * q;
    s.x = maskPixel(p, total, v.x, previous.x, tmin, range, alpha, threshold, label.x);
    s.y = maskPixel(p + 1u, total, v.y, previous.y, tmin, range, alpha, threshold, label.y);
    s.z = maskPixel(p + 2u, total, v.z, previous.z, tmin, range, alpha, threshold, label.z);
    s.w = maskPixel(p + 3u, total, v.w, previous.w, tmin, range, alpha, threshold, label.w);
    smoothed[q] = s;
    labels[q] = label;
  }
}

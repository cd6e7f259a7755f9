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
layout(std430, binding = 1) readonly buffer T { float t[]; };
layout(std430, binding = 2) buffer State { Threshold state; };
layout(std430, binding = 3) buffer Smoothed { float smoothed[]; };
layout(std430, binding = 4) writeonly buffer Labels { uint labels[]; };
layout(std430, binding = 5) writeonly buffer HotList { uint hot_list[]; };
layout(push_constant) uniform Push { uint reset; } pc;

void main() {
  uint total = params.visible.size.x * params.visible.size.y;
  float tmin = state.t_min, range = state.t_max - state.t_min, alpha = params.threshold.y;
  float threshold = state.t_adaptive_smoothed;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    float v = t[p];
    bool valid = isFiniteBits(v);
    float norm = 0.0;
    if (valid && range > 0.0) {
      precise float q = (v - tmin) / range;
      norm = clamp(q, 0.0, 1.0);
    }
    precise float blended = alpha * norm + (1.0 - alpha) * smoothed[p];
    float s = valid ? (pc.reset != 0u ? norm : blended) : 0.0;
    smoothed[p] = s;
    bool hot = valid && s > threshold;
    labels[p] = hot ? p : kNoLabel;
    if (hot) hot_list[atomicAdd(state.hot_pixels, 1u)] = p;
  }
}

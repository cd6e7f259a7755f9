#version 460
// Fusion stage 7: the hot mask in the thermal camera's own grid, for the colouriser that samples
// temperature through the thermal camera (registration at a scene depth would misplace it by the
// camera baseline's parallax). Hot where the unsmoothed normalised temperature is above the
// frame's smoothed threshold; no area filter (regions are a visible-grid product). 1 hot, 0 not.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer T { float t[]; };
layout(std430, binding = 2) readonly buffer State { Threshold state; };
layout(std430, binding = 3) writeonly buffer Hot { uint hot[]; };

void main() {
  uint total = params.thermal.size.x * params.thermal.size.y;
  float tmin = state.t_min, range = state.t_max - state.t_min;
  float threshold = state.t_adaptive_smoothed;
  ItemRange pItems = itemRange(total);
  for (uint p = pItems.first; p < pItems.end; p += pItems.step) {
    float v = t[p];
    bool valid = isFiniteBits(v) && range > 0.0;
    precise float q = (v - tmin) / range;
    hot[p] = (valid && clamp(q, 0.0, 1.0) > threshold) ? 1u : 0u;
  }
}

#version 460
// Fusion stage 7: the hot mask in the thermal camera's own grid, for the colouriser that samples
// temperature through the thermal camera (registration at a scene depth would misplace it by the
// camera baseline's parallax). Hot where the unsmoothed normalised temperature is above the
// frame's smoothed threshold; no area filter (regions are a visible-grid product). 1 hot, 0 not.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer T { vec4 t4[]; };  // padded to a multiple of 4 pixels
layout(std430, binding = 2) readonly buffer State { Threshold state; };
layout(std430, binding = 3) writeonly buffer Hot { uvec4 hot4[]; };  // the same padding

// Four pixels per invocation, one 16-byte load and store (CPU drivers run every access as a loop
// over the lanes); the tail quad's padding pixels are written 0.
void main() {
  uint total = params.thermal.size.x * params.thermal.size.y;
  float tmin = state.t_min, range = state.t_max - state.t_min;
  float threshold = state.t_adaptive_smoothed;
  ItemRange qItems = itemRange((total + 3u) / 4u);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    vec4 v = t4[q];
    uint p = 4u * q;
    bvec4 inside = bvec4(p < total, p + 1u < total, p + 2u < total, p + 3u < total);
    bvec4 valid = bvec4(isFiniteBits(v.x), isFiniteBits(v.y), isFiniteBits(v.z), isFiniteBits(v.w));
    precise vec4 n = (v - tmin) / range;
    bvec4 above = greaterThan(clamp(n, 0.0, 1.0), vec4(threshold));
    bool anyRange = range > 0.0;
    hot4[q] = uvec4(inside.x && valid.x && anyRange && above.x ? 1u : 0u, inside.y && valid.y && anyRange && above.y ? 1u : 0u,
                    inside.z && valid.z && anyRange && above.z ? 1u : 0u, inside.w && valid.w && anyRange && above.w ? 1u : 0u);
  }
}

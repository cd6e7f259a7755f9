#version 460
// Fusion stage 3a: histogram of the valid registered temperatures over [min, max] of the frame
// (from the statistics reduction), for the robust percentiles T_min and T_max.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"
#include "moments.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer T { float t[]; };
layout(std430, binding = 2) readonly buffer Stats { Moments stats; };
layout(std430, binding = 3) buffer Histogram { uint histogram[]; };

const uint kBins = 1024u;
shared uint s_hist[kBins];

uint binOf(float v, float lo, float hi) {
  if (!(hi > lo)) return 0u;
  precise float f = (v - lo) / (hi - lo) * float(kBins);
  return min(uint(max(f, 0.0)), kBins - 1u);
}

void main() {
  for (uint b = gl_LocalInvocationIndex; b < kBins; b += gl_WorkGroupSize.x) s_hist[b] = 0u;
  barrier();
  uint total = params.visible.size.x * params.visible.size.y;
  float lo = stats.mn, hi = stats.mx;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    float v = t[p];
    if (isFiniteBits(v)) atomicAdd(s_hist[binOf(v, lo, hi)], 1u);
  }
  barrier();
  for (uint b = gl_LocalInvocationIndex; b < kBins; b += gl_WorkGroupSize.x)
    if (s_hist[b] != 0u) atomicAdd(histogram[b], s_hist[b]);
}

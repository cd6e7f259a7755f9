#version 460
// Fusion stage 3a: histogram of the valid temperatures over [min, max] of the frame (from the
// statistics reduction), for the robust percentiles T_min and T_max. The image is the registered
// temperature (visible grid) or, in mapping mode, the thermal grid: pc.count pixels.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"
#include "moments.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer T { vec4 t[]; };  // a multiple of 4 values
layout(std430, binding = 2) readonly buffer Stats { Moments stats; };
layout(std430, binding = 3) buffer Histogram { uint histogram[]; };
layout(push_constant) uniform Push { uint count; } pc;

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
  uint total = pc.count;
  float lo = stats.mn, hi = stats.mx;
  uint quads = (total + 3u) / 4u;
  ItemRange qItems = itemRange(quads);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    vec4 v = t[q];  // one 16-byte load for four pixels
    uint p = 4u * q;
    if (p < total && isFiniteBits(v.x)) atomicAdd(s_hist[binOf(v.x, lo, hi)], 1u);
    if (p + 1u < total && isFiniteBits(v.y)) atomicAdd(s_hist[binOf(v.y, lo, hi)], 1u);
    if (p + 2u < total && isFiniteBits(v.z)) atomicAdd(s_hist[binOf(v.z, lo, hi)], 1u);
    if (p + 3u < total && isFiniteBits(v.w)) atomicAdd(s_hist[binOf(v.w, lo, hi)], 1u);
  }
  barrier();
  for (uint b = gl_LocalInvocationIndex; b < kBins; b += gl_WorkGroupSize.x)
    if (s_hist[b] != 0u) atomicAdd(histogram[b], s_hist[b]);
}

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
// kRows > 1 (its work-group size; CPU devices): each invocation counts into a row of its own with
// plain increments, and the rows are summed at the end. On lavapipe a shared-memory atomic is a
// locked instruction per lane, which made the histogram cost as much as a full-image pass.
// The host gives such a kernel a work-group size of exactly kRows (thermal_fusion.cpp:
// histogramDesc): more invocations would count past the rows.
layout(constant_id = 1) const uint kRows = 1u;
shared uint s_hist[kBins * kRows];

uint binOf(float v, float lo, float hi) {
  if (!(hi > lo)) return 0u;
  precise float f = (v - lo) / (hi - lo) * float(kBins);
  return min(uint(max(f, 0.0)), kBins - 1u);
}

void count(uint rowStart, float v, float lo, float hi) {
  uint b = rowStart + binOf(v, lo, hi);
  if (kRows > 1u) s_hist[b] += 1u;
  else atomicAdd(s_hist[b], 1u);
}

void main() {
  for (uint b = gl_LocalInvocationIndex; b < kBins * kRows; b += gl_WorkGroupSize.x) s_hist[b] = 0u;
  barrier();
  uint total = pc.count;
  float lo = stats.mn, hi = stats.mx;
  uint quads = (total + 3u) / 4u;
  uint rowStart = kRows > 1u ? gl_LocalInvocationIndex * kBins : 0u;
  ItemRange qItems = itemRange(quads);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    vec4 v = t[q];  // one 16-byte load for four pixels
    uint p = 4u * q;
    if (p < total && isFiniteBits(v.x)) count(rowStart, v.x, lo, hi);
    if (p + 1u < total && isFiniteBits(v.y)) count(rowStart, v.y, lo, hi);
    if (p + 2u < total && isFiniteBits(v.z)) count(rowStart, v.z, lo, hi);
    if (p + 3u < total && isFiniteBits(v.w)) count(rowStart, v.w, lo, hi);
  }
  barrier();
  for (uint b = gl_LocalInvocationIndex; b < kBins; b += gl_WorkGroupSize.x) {
    uint sum = 0u;
    for (uint r = 0u; r < kRows; ++r) sum += s_hist[r * kBins + b];
    if (sum != 0u) atomicAdd(histogram[b], sum);
  }
}

#version 460
// Fusion stage 3b (one thread): the paper's adaptive threshold
//   T_adaptive = clip((mu + k sigma - T_min) / (T_max - T_min), 0, 1)
// with T_min, T_max fixed or the robust percentiles of the histogram, then its temporal smoothing
// s = alpha T_adaptive + (1 - alpha) s_previous (s = T_adaptive on a reset). A frame without
// valid pixels or with T_max = T_min gives T_adaptive = 0 and an empty mask.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"
#include "moments.glsl"

layout(local_size_x = 1) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Stats { Moments stats; };
layout(std430, binding = 2) readonly buffer Histogram { uint histogram[]; };
layout(std430, binding = 3) buffer State { Threshold state; };
layout(push_constant) uniform Push { uint reset; } pc;

const uint kBins = 1024u;

// The centre of the bin holding the p-quantile: the first bin whose cumulative count reaches p n.
float quantile(float p, float lo, float hi, uint n) {
  precise float target = p * float(n);
  uint cumulative = 0u;
  uint bin = kBins - 1u;
  for (uint b = 0u; b < kBins; ++b) {
    cumulative += histogram[b];
    if (float(cumulative) >= target) {
      bin = b;
      break;
    }
  }
  precise float v = lo + (float(bin) + 0.5) * ((hi - lo) / float(kBins));
  return clamp(v, lo, hi);
}

void main() {
  uint n = stats.n;
  float mu = n > 0u ? stats.mean : 0.0;
  float sigma = n > 0u ? sqrt(max(stats.m2, 0.0) / float(n)) : 0.0;
  float tmin = params.threshold.z, tmax = params.threshold.w;
  if (params.mode.y == 1u) {
    tmin = n > 0u ? quantile(params.percentiles.x, stats.mn, stats.mx, n) : 0.0;
    tmax = n > 0u ? quantile(params.percentiles.y, stats.mn, stats.mx, n) : 0.0;
  }
  float k = params.threshold.x, alpha = params.threshold.y;
  float range = tmax - tmin;
  float ta = 0.0;
  if (n > 0u && range > 0.0) {
    precise float raw = (mu + k * sigma - tmin) / range;
    ta = clamp(raw, 0.0, 1.0);
  }
  precise float smoothed = alpha * ta + (1.0 - alpha) * state.t_adaptive_smoothed;
  state.mu = mu;
  state.sigma = sigma;
  state.t_min = tmin;
  state.t_max = tmax;
  state.t_adaptive = ta;
  state.t_adaptive_smoothed = pc.reset != 0u ? ta : smoothed;
  state.valid_pixels = n;
  state.region_count = 0u;
  state.region_overflow = 0u;
  state.raw_regions = 0u;
  state.slots = 0u;
  state.hot_pixels = 0u;
}

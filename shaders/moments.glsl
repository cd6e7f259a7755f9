// Count, mean, sum of squared deviations (M2), min and max of a set of values, merged pairwise
// with Chan et al.'s formula. Mean and M2 instead of sum and sum of squares: no catastrophic
// cancellation for large values with small spread, and a constant image gives exactly zero.
// Mirrored on the host by gpu::GpuMoments.
#ifndef THERMOMAP_MOMENTS_GLSL
#define THERMOMAP_MOMENTS_GLSL
#include "common.glsl"

struct Moments {
  uint n;
  float mean;
  float m2;
  float mn;
  float mx;
};

Moments emptyMoments() { return Moments(0u, 0.0, 0.0, kInf, -kInf); }

void addValue(inout Moments m, float x) {
  m.n += 1u;
  precise float d = x - m.mean;
  m.mean = m.mean + d / float(m.n);
  precise float d2 = x - m.mean;
  m.m2 = m.m2 + d * d2;
  m.mn = min(m.mn, x);
  m.mx = max(m.mx, x);
}

// An empty side has mean 0, so merging with it returns the other side unchanged (bit for bit).
Moments mergeMoments(Moments a, Moments b) {
  uint n = a.n + b.n;
  if (n == 0u) return emptyMoments();
  precise float delta = b.mean - a.mean;
  precise float fb = float(b.n) / float(n);
  Moments r;
  r.n = n;
  r.mean = a.mean + delta * fb;
  r.m2 = (a.m2 + b.m2) + delta * delta * float(a.n) * fb;
  r.mn = min(a.mn, b.mn);
  r.mx = max(a.mx, b.mx);
  return r;
}

#endif

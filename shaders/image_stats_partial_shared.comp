#version 460
// Image statistics, pass 1, plain shared-memory tree (devices without subgroup shuffles).
#extension GL_GOOGLE_include_directive : require
#include "image_stats.glsl"

Moments reduceGroup(Moments mine) {
  uint t = gl_LocalInvocationIndex;
  s_moments[t] = mine;
  barrier();
  for (uint s = gl_WorkGroupSize.x / 2u; s > 0u; s >>= 1u) {
    if (t < s) s_moments[t] = mergeMoments(s_moments[t], s_moments[t + s]);
    barrier();
  }
  return s_moments[0];
}

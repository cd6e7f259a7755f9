#version 460
// Image statistics, pass 2: one work group merges every partial into result[0].
#extension GL_GOOGLE_include_directive : require
#include "moments.glsl"

layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Partials { Moments partials[]; };
layout(std430, binding = 1) writeonly buffer Result { Moments result; };

layout(push_constant) uniform Push { uint count; } pc;

shared Moments s_moments[gl_WorkGroupSize.x];

void main() {
  uint t = gl_LocalInvocationIndex;
  Moments m = emptyMoments();
  for (uint i = t; i < pc.count; i += gl_WorkGroupSize.x) m = mergeMoments(m, partials[i]);
  s_moments[t] = m;
  barrier();
  for (uint s = gl_WorkGroupSize.x / 2u; s > 0u; s >>= 1u) {
    if (t < s) s_moments[t] = mergeMoments(s_moments[t], s_moments[t + s]);
    barrier();
  }
  if (t == 0u) result = s_moments[0];
}

#version 460
// Image statistics, pass 1, subgroup butterfly (shuffle xor) then one merge per subgroup.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#include "image_stats.glsl"

Moments reduceGroup(Moments m) {
  for (uint offset = gl_SubgroupSize / 2u; offset > 0u; offset >>= 1u) {
    Moments other = Moments(subgroupShuffleXor(m.n, offset), subgroupShuffleXor(m.mean, offset),
                            subgroupShuffleXor(m.m2, offset), subgroupShuffleXor(m.mn, offset),
                            subgroupShuffleXor(m.mx, offset));
    m = mergeMoments(m, other);
  }
  if (subgroupElect()) s_moments[gl_SubgroupID] = m;
  barrier();
  Moments group = emptyMoments();
  if (gl_LocalInvocationIndex == 0u)
    for (uint s = 0u; s < gl_NumSubgroups; ++s) group = mergeMoments(group, s_moments[s]);
  return group;
}

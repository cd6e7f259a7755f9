// One Moments partial per work group (gpu::ImageStatsReducer merges them): the image statistics'
// first pass, and kernels that reduce the image they write on the way (the fusion's radiometric
// and registration stages), so that no pass reads it back only for its statistics.
// Include after moments.glsl and the shader's local_size layout, with MOMENT_PARTIALS_BINDING
// defined; with MOMENTS_SUBGROUP defined (and GL_KHR_shader_subgroup_basic and _shuffle enabled:
// devices with subgroup shuffles) the invocations combine by subgroup butterflies and one merge
// per subgroup, else by a shared-memory tree.
#ifndef THERMOMAP_MOMENTS_GROUP_GLSL
#define THERMOMAP_MOMENTS_GROUP_GLSL

layout(std430, binding = MOMENT_PARTIALS_BINDING) writeonly buffer MomentPartials { Moments momentPartials[]; };

shared Moments s_groupMoments[gl_WorkGroupSize.x];

// The valid (finite) values of a quad of pixels p0 .. p0 + 3, those below `total` (a quad
// kernel's tail quad holds padding).
void addQuad(inout Moments m, vec4 v, uint p0, uint total) {
  if (p0 < total && isFiniteBits(v.x)) addValue(m, v.x);
  if (p0 + 1u < total && isFiniteBits(v.y)) addValue(m, v.y);
  if (p0 + 2u < total && isFiniteBits(v.z)) addValue(m, v.z);
  if (p0 + 3u < total && isFiniteBits(v.w)) addValue(m, v.w);
}

// Every invocation of the group calls it (barriers inside) with its own Moments.
void writeGroupMoments(Moments m) {
#ifdef MOMENTS_SUBGROUP
  for (uint offset = gl_SubgroupSize / 2u; offset > 0u; offset >>= 1u) {
    Moments other = Moments(subgroupShuffleXor(m.n, offset), subgroupShuffleXor(m.mean, offset),
                            subgroupShuffleXor(m.m2, offset), subgroupShuffleXor(m.mn, offset),
                            subgroupShuffleXor(m.mx, offset));
    m = mergeMoments(m, other);
  }
  if (subgroupElect()) s_groupMoments[gl_SubgroupID] = m;
  barrier();
  if (gl_LocalInvocationIndex == 0u) {
    Moments group = emptyMoments();
    for (uint s = 0u; s < gl_NumSubgroups; ++s) group = mergeMoments(group, s_groupMoments[s]);
    momentPartials[gl_WorkGroupID.x] = group;
  }
#else
  uint t = gl_LocalInvocationIndex;
  s_groupMoments[t] = m;
  barrier();
  for (uint s = gl_WorkGroupSize.x / 2u; s > 0u; s >>= 1u) {
    if (t < s) s_groupMoments[t] = mergeMoments(s_groupMoments[t], s_groupMoments[t + s]);
    barrier();
  }
  if (t == 0u) momentPartials[gl_WorkGroupID.x] = s_groupMoments[0];
#endif
}

#endif

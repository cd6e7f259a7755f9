#version 460
// Image statistics, pass 1, subgroup butterfly (shuffle xor) then one merge per subgroup.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#define MOMENTS_SUBGROUP 1
#include "image_stats.glsl"

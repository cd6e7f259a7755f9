#version 460
// Fusion stage 1 (fusion_radiometric.glsl); with kMoments, the group's partial by subgroup shuffles.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#define MOMENTS_SUBGROUP 1
#include "fusion_radiometric.glsl"

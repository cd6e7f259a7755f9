#version 460
// Fusion stage 2b (fusion_register.glsl); the group's Moments partial by subgroup shuffles.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#define MOMENTS_SUBGROUP 1
#include "fusion_register.glsl"

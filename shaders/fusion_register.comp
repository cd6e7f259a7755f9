#version 460
// Fusion stage 2b (fusion_register.glsl); the group's Moments partial by a shared-memory tree.
#extension GL_GOOGLE_include_directive : require
#include "fusion_register.glsl"

#version 460
// Image statistics, pass 1, plain shared-memory tree (devices without subgroup shuffles).
#extension GL_GOOGLE_include_directive : require
#include "image_stats.glsl"

#version 460
// Voxel merge, 32-bit owner-word key insertion (see voxel_merge.glsl).
#extension GL_GOOGLE_include_directive : require
#include "voxel_merge.glsl"

#version 460
// Voxel accumulation, 32-bit owner-word key insertion for devices without 64-bit atomics.
#extension GL_GOOGLE_include_directive : require
#include "voxel_accumulate.glsl"

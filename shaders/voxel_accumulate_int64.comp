#version 460
// Voxel accumulation, 64-bit atomicCompSwap key insertion (see voxel_accumulate.glsl).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#define VOXEL_INT64 1
#include "voxel_accumulate.glsl"

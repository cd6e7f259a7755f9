#version 460
// Voxel merge (grow, stream out, stream in), 64-bit key insertion (see voxel_merge.glsl).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#define VOXEL_INT64 1
#include "voxel_merge.glsl"

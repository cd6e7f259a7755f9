#version 460
// Splatting by one 64-bit atomicMin of (depth bits << 32 | colour) per covered pixel.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "splat.glsl"

layout(std430, binding = 2) buffer Frame { uint64_t frame[]; };

void main() {
  loadSplatParams();
  ItemRange iItems = itemRange(g_s.info.z);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step)
    FOR_EACH_COVERED_PIXEL(i, { atomicMin(frame[pixel], (uint64_t(floatBitsToUint(depth)) << 32) | uint64_t(colour)); })
}

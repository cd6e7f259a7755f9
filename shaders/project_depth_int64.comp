#version 460
// Depth buffer by one 64-bit atomicMin of (depth bits << 32 | point index) per point: the
// nearest point wins, ties go to the lowest index, independent of thread order.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "project_depth.glsl"

layout(std430, binding = 2) buffer Depth { uint64_t depth_index[]; };

void main() {
  beginCounts();
  ItemRange iItems = itemRange(pc.count);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step) {
    float depth;
    uint pixel;
    if (projectIndex(i, depth, pixel) == kProjected)
      atomicMin(depth_index[pixel], (uint64_t(floatBitsToUint(depth)) << 32) | uint64_t(i));
  }
  endCounts();
}

#version 460
// Runtime self-test kernel: dst[i] = src[i] * factor (tests of bindings and barriers).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Src { float src[]; };
layout(std430, binding = 1) writeonly buffer Dst { float dst[]; };
layout(push_constant) uniform Push { uint count; float factor; } pc;
void main() {
  ItemRange iItems = itemRange(pc.count);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step)
    dst[i] = src[i] * pc.factor;
}

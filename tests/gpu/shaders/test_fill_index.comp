#version 460
// Runtime self-test kernel: data[i] = i * scale + offset (tests of Kernel, Stream, barriers).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) writeonly buffer Data { float data[]; };
layout(push_constant) uniform Push { uint count; float scale; float offset; } pc;
void main() {
  ItemRange iItems = itemRange(pc.count);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step)
    data[i] = float(i) * pc.scale + pc.offset;
}

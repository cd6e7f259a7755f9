#version 460
// Runtime self-test kernel: data[i] = i + offset for i < counts[countWord], a count the GPU wrote
// (tests of indirect dispatches: IndirectCount, Stream::dispatchIndirect).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 1) writeonly buffer Data { uint data[]; };
layout(push_constant) uniform Push { uint countWord; uint offset; } pc;
void main() {
  ItemRange iItems = itemRange(counts[pc.countWord]);
  for (uint i = iItems.first; i < iItems.end; i += iItems.step)
    data[i] = i + pc.offset;
}

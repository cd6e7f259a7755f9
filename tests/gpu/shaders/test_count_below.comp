#version 460
// Runtime self-test kernel: counts[countIndex] += the number of values[i] < threshold, i < count
// (an append's item count, left on the GPU for an indirect dispatch; tests of IndirectCount).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Values { uint values[]; };
layout(std430, binding = 1) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push { uint count; uint threshold; uint countIndex; } pc;
void main() {
  ItemRange iItems = itemRange(pc.count);
  uint below = 0u;
  for (uint i = iItems.first; i < iItems.end; i += iItems.step)
    below += values[i] < pc.threshold ? 1u : 0u;
  if (below != 0u) atomicAdd(counts[pc.countIndex], below);
}

#version 460
// 32-bit insertion path: after a dispatch, every slot claimed by an item of that dispatch (owner
// 1 + item) becomes settled, so the next dispatch reads its key from keys[] (voxel_table.glsl).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) buffer Owner { uint owner[]; };
layout(push_constant) uniform Push { uint capacity; } pc;

void main() {
  ItemRange sItems = itemRange(pc.capacity);
  for (uint s = sItems.first; s < sItems.end; s += sItems.step)
    if (owner[s] != 0u) owner[s] = 0xffffffffu;
}

#version 460
// The centroids of the map's voxels as points (vec4, w = 1), appended in slot order of arrival:
// the "active map" input of the colouriser (re-colouring voxels from a new image). The order
// depends on thread timing, the set does not.
#extension GL_GOOGLE_include_directive : require
#include "voxel_table.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) writeonly buffer Out { vec4 centres[]; };
layout(std430, binding = 1) buffer Count { uint outCount[]; };  // [0] written, [1] did not fit
layout(push_constant) uniform Push {
  uint capacity;
  uint maxOut;
  float voxelSize;
  float cosHalfAngle;  // keep centroids within this angle of the axis...
  vec4 apex;           // ...seen from apex.xyz, at most apex.w away (gpu::ViewCone)
  vec4 axis;
  uint onlyUnobserved;  // 1: only voxels without an RGB sample or without a temperature sample
} pc;

void main() {
  for (uint s = gl_GlobalInvocationID.x; s < pc.capacity; s += gridStride()) {
    uvec2 k = slotKey(s);
    uvec4 g = slotGeometry(s);
    if (k == kEmptyKey || g.x == 0u) continue;
    if (pc.onlyUnobserved != 0u && colour[s].bw.y != 0u && temp[s].countSum.x != 0u) continue;
    precise vec3 offset = (vec3(g.yzw) / float(g.x) + 0.5) / 1024.0;
    precise vec3 c = (vec3(unpackKey(k)) + offset) * pc.voxelSize;
    vec3 d = c - pc.apex.xyz;
    float r = length(d);
    if (r > pc.apex.w || dot(d, pc.axis.xyz) < pc.cosHalfAngle * r) continue;
    uint i = atomicAdd(outCount[0], 1u);
    if (i < pc.maxOut) centres[i] = vec4(c, 1.0);
    else atomicAdd(outCount[1], 1u);
  }
}

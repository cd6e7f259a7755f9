// Bindings and per-point work shared by the depth-buffer projection kernels. Each kernel
// declares binding 2 (the depth|index buffer) itself: as uint64 for the 64-bit atomicMin path,
// as pairs of uint (index, depth bits) for the 32-bit two-pass path. Both have one layout in
// memory: little-endian uint64 = (depth bits << 32) | index, empty = all ones.
#include "camera.glsl"

layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Camera { GpuCamera cam; };
layout(std430, binding = 3) writeonly buffer Uv { vec2 uv_out[]; };
layout(std430, binding = 4) buffer Counters { uint counters[]; };

layout(push_constant) uniform Push {
  uint count;
  uint record;  // 1: write uv and count outcomes (the first pass), 0: only project
} pc;

shared uint s_counts[kNumProjectionOutcomes];

// The camera, read once per invocation (loadCamera(), which beginCounts() calls): read per point,
// CPU drivers load its 128 bytes lane by lane.
GpuCamera g_cam;
void loadCamera() { g_cam = cam; }

void beginCounts() {
  loadCamera();
  if (gl_LocalInvocationIndex < kNumProjectionOutcomes) s_counts[gl_LocalInvocationIndex] = 0u;
  barrier();
}

void endCounts() {
  barrier();
  if (gl_LocalInvocationIndex < kNumProjectionOutcomes && s_counts[gl_LocalInvocationIndex] != 0u)
    atomicAdd(counters[gl_LocalInvocationIndex], s_counts[gl_LocalInvocationIndex]);
}

uint projectIndex(uint i, out float depth, out uint pixel) {
  vec2 uv;
  uint outcome = projectPoint(g_cam, points[i].xyz, uv, depth, pixel);
  if (pc.record != 0u) {
    uv_out[i] = uv;
    atomicAdd(s_counts[outcome], 1u);
  }
  return outcome;
}

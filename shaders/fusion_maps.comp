#version 460
// Fusion stage 2a: the thermal registration map of the undistorted visible grid (the visible
// camera's own K): per output pixel the quantised position in the thermal image of the pixel's
// ray at the scene depth (or the per-pixel depth image), packed (fusion.glsl). It depends only on
// the geometry and the depth, so it is computed once and reused frame after frame unless a depth
// image comes with the frame. The visible undistortion map never changes: the host computes it.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Depth { float depth[]; };
layout(std430, binding = 2) writeonly buffer ThermalMap { uint t_map[]; };
layout(push_constant) uniform Push { uint use_depth; } pc;

void main() {
  uvec2 vsize = params.visible.size.xy;
  uint total = vsize.x * vsize.y;
  // Read once: read per pixel, CPU drivers load the parameters lane by lane.
  GpuCamera thermal = params.thermal;
  vec4 fc = params.visible.focal_centre;
  float sceneDepth = params.blend.w;
  ItemRange pItems = itemRange(total);
  for (uint p = pItems.first; p < pItems.end; p += pItems.step) {
    uint v = p / vsize.x, u = p - v * vsize.x;
    precise float x = (float(u) - fc.z) / fc.x;
    precise float y = (float(v) - fc.w) / fc.y;
    uint packed = kNoPacked;
    float d = pc.use_depth != 0u ? depth[p] : sceneDepth;
    if (isFiniteBits(d) && d > 0.0) {
      vec2 tuv;
      float tz;
      uint pixel;
      // projectPoint applies the thermal camera's T_C_W, which holds T_T_V.
      if (projectPoint(thermal, vec3(x * d, y * d, d), tuv, tz, pixel) == kProjected)
        packed = packAbsolute(quantisePosition(tuv), thermal.size.xy);
    }
    t_map[p] = packed;
  }
}

#version 460
// Fusion stage 2a: the registration maps of the undistorted visible grid (the visible camera's
// own K): per output pixel the quantised position in the distorted visible image, and the
// quantised position in the thermal image of the pixel's ray at the scene depth (or the per-pixel
// depth image). They depend only on the geometry (and the depth image), so they are computed once
// and reused frame after frame unless a depth image comes with the frame.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Depth { float depth[]; };
layout(std430, binding = 2) writeonly buffer RgbMap { ivec2 rgb_map[]; };
layout(std430, binding = 3) writeonly buffer ThermalMap { ivec2 t_map[]; };
layout(push_constant) uniform Push { uint use_depth; } pc;

void main() {
  uvec2 vsize = params.visible.size.xy;
  uint total = vsize.x * vsize.y;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    uint v = p / vsize.x, u = p - v * vsize.x;
    vec4 fc = params.visible.focal_centre;
    precise float x = (float(u) - fc.z) / fc.x;
    precise float y = (float(v) - fc.w) / fc.y;

    float k1 = params.visible.radial.x, k2 = params.visible.radial.y, k3 = params.visible.radial.z;
    float p1 = params.visible.tangential.x, p2 = params.visible.tangential.y;
    precise float r2 = x * x + y * y;
    precise float radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    precise float xy2 = 2.0 * x * y;
    precise float xd = x * radial + p1 * xy2 + p2 * (r2 + 2.0 * x * x);
    precise float yd = y * radial + p1 * (r2 + 2.0 * y * y) + p2 * xy2;
    precise float su = fc.x * xd + fc.z;
    precise float sv = fc.y * yd + fc.w;
    rgb_map[p] = quantisePosition(vec2(su, sv));

    ivec2 tq = ivec2(kNoPosition);
    float d = pc.use_depth != 0u ? depth[p] : params.blend.w;
    if (isFiniteBits(d) && d > 0.0) {
      vec2 tuv;
      float tz;
      uint pixel;
      // projectPoint applies the thermal camera's T_C_W, which holds T_T_V.
      if (projectPoint(params.thermal, vec3(x * d, y * d, d), tuv, tz, pixel) == kProjected) tq = quantisePosition(tuv);
    }
    t_map[p] = tq;
  }
}

#version 460
// Fusion stage 2: registration into the undistorted visible grid (the visible camera's own K).
// RGB: the distorted source position of every output pixel, bilinear with a black border (as
// cv::undistort). Temperature: the output pixel's ray at the scene depth (or the per-pixel depth
// image) into the thermal camera, bilinear; invalid (NaN) where a tap with weight is outside the
// thermal image or invalid. The identity warp (already registered images) copies both.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Rgba { uint rgba[]; };
layout(std430, binding = 2) readonly buffer ThermalT { float thermal_t[]; };
layout(std430, binding = 3) readonly buffer Depth { float depth[]; };
layout(std430, binding = 4) writeonly buffer RgbOut { uint rgb_out[]; };
layout(std430, binding = 5) writeonly buffer TOut { float t_out[]; };
layout(push_constant) uniform Push { uint use_depth; } pc;

vec3 tapRgb(ivec2 q, uvec2 size) {
  if (q.x < 0 || q.y < 0 || q.x >= int(size.x) || q.y >= int(size.y)) return vec3(0.0);
  return unpackRgb(rgba[uint(q.y) * size.x + uint(q.x)]);
}

// Replicated border for the value; validity requires every tap with a non-zero weight inside.
float tapT(ivec2 q, uvec2 size, float w, inout bool valid) {
  bool inside = q.x >= 0 && q.y >= 0 && q.x < int(size.x) && q.y < int(size.y);
  ivec2 c = clamp(q, ivec2(0), ivec2(size) - 1);
  float v = thermal_t[uint(c.y) * size.x + uint(c.x)];
  if (w != 0.0 && (!inside || !isFiniteBits(v))) valid = false;
  return isFiniteBits(v) ? v : 0.0;
}

void main() {
  uvec2 vsize = params.visible.size.xy;
  uvec2 tsize = params.thermal.size.xy;
  uint total = vsize.x * vsize.y;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    uint v = p / vsize.x, u = p - v * vsize.x;
    if (params.mode.w == 0u) {
      rgb_out[p] = rgba[p];
      float t = thermal_t[p];
      t_out[p] = isFiniteBits(t) ? t : kNaN;
      continue;
    }
    vec4 fc = params.visible.focal_centre;
    precise float x = (float(u) - fc.z) / fc.x;
    precise float y = (float(v) - fc.w) / fc.y;

    // RGB: where this undistorted pixel lies in the distorted visible image.
    float k1 = params.visible.radial.x, k2 = params.visible.radial.y, k3 = params.visible.radial.z;
    float p1 = params.visible.tangential.x, p2 = params.visible.tangential.y;
    precise float r2 = x * x + y * y;
    precise float radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    precise float xy2 = 2.0 * x * y;
    precise float xd = x * radial + p1 * xy2 + p2 * (r2 + 2.0 * x * x);
    precise float yd = y * radial + p1 * (r2 + 2.0 * y * y) + p2 * xy2;
    precise float su = fc.x * xd + fc.z;
    precise float sv = fc.y * yd + fc.w;
    ivec2 base;
    vec4 w;
    bilinearTaps(vec2(su, sv), base, w);
    precise vec3 c = tapRgb(base, vsize) * w.x + tapRgb(base + ivec2(1, 0), vsize) * w.y +
                     tapRgb(base + ivec2(0, 1), vsize) * w.z + tapRgb(base + ivec2(1, 1), vsize) * w.w;
    rgb_out[p] = packRgba(c);

    // Temperature: the ray at depth d into the thermal camera.
    float d = pc.use_depth != 0u ? depth[p] : params.blend.w;
    float t = kNaN;
    if (isFiniteBits(d) && d > 0.0) {
      vec3 pv = vec3(x * d, y * d, d);
      vec2 tuv;
      float tz;
      uint pixel;
      // projectPoint applies T_C_W of its camera: the thermal camera's holds T_T_V.
      if (projectPoint(params.thermal, pv, tuv, tz, pixel) == kProjected) {
        bilinearTaps(tuv, base, w);
        bool valid = true;
        precise float tv = tapT(base, tsize, w.x, valid) * w.x + tapT(base + ivec2(1, 0), tsize, w.y, valid) * w.y +
                           tapT(base + ivec2(0, 1), tsize, w.z, valid) * w.z + tapT(base + ivec2(1, 1), tsize, w.w, valid) * w.w;
        if (valid) t = tv;
      }
    }
    t_out[p] = t;
  }
}

#version 460
// Fusion stage 2b: registration into the undistorted visible grid through the maps of stage 2a.
// RGB: bilinear with a black border (as cv::undistort). Temperature: bilinear; invalid (NaN)
// where a tap with weight lies outside the thermal image or is itself invalid. The identity warp
// (already registered images) copies both.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Params { FusionParams params; };
layout(std430, binding = 1) readonly buffer Rgba { uint rgba[]; };
layout(std430, binding = 2) readonly buffer ThermalT { float thermal_t[]; };
layout(std430, binding = 3) readonly buffer RgbMap { ivec2 rgb_map[]; };
layout(std430, binding = 4) readonly buffer ThermalMap { ivec2 t_map[]; };
layout(std430, binding = 5) writeonly buffer RgbOut { uint rgb_out[]; };
layout(std430, binding = 6) writeonly buffer TOut { float t_out[]; };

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
    if (params.mode.w == 0u) {
      rgb_out[p] = rgba[p];
      float t = thermal_t[p];
      t_out[p] = isFiniteBits(t) ? t : kNaN;
      continue;
    }
    ivec2 base;
    vec4 w;
    bilinearTaps(rgb_map[p], base, w);
    precise vec3 c = tapRgb(base, vsize) * w.x + tapRgb(base + ivec2(1, 0), vsize) * w.y +
                     tapRgb(base + ivec2(0, 1), vsize) * w.z + tapRgb(base + ivec2(1, 1), vsize) * w.w;
    rgb_out[p] = packRgba(c);

    float t = kNaN;
    ivec2 tq = t_map[p];
    if (tq.x != kNoPosition) {
      bilinearTaps(tq, base, w);
      bool valid = true;
      precise float tv = tapT(base, tsize, w.x, valid) * w.x + tapT(base + ivec2(1, 0), tsize, w.y, valid) * w.y +
                         tapT(base + ivec2(0, 1), tsize, w.z, valid) * w.z + tapT(base + ivec2(1, 1), tsize, w.w, valid) * w.w;
      if (valid) t = tv;
    }
    t_out[p] = t;
  }
}

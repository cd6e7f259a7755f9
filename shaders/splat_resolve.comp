#version 460
// Resolve: colour (alpha forced opaque) or background; optional eye-dome lighting darkens a
// pixel by exp(-100 strength * sum over its covered 4-neighbours of max(0, log depth - log their depth)).
#extension GL_GOOGLE_include_directive : require
#include "splat.glsl"

layout(std430, binding = 2) readonly buffer Frame { uint words[]; };
layout(std430, binding = 3) writeonly buffer Image { uint image[]; };

void main() {
  loadSplatParams();
  uint n = g_s.info.x * g_s.info.y;
  ItemRange pItems = itemRange(n);
  for (uint p = pItems.first; p < pItems.end; p += pItems.step) {
    uint d = words[2u * p + 1u];
    if (d == 0xffffffffu) {
      image[p] = g_s.background.x;
      continue;
    }
    uint c = words[2u * p] | 0xff000000u;
    if (g_s.splat.w > 0.0) {
      int x = int(p % g_s.info.x), y = int(p / g_s.info.x);
      float ld = log(uintBitsToFloat(d)), sum = 0.0;
      ivec2 offs[4] = ivec2[](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
      for (int k = 0; k < 4; ++k) {
        int xn = x + offs[k].x, yn = y + offs[k].y;
        if (xn < 0 || yn < 0 || xn >= int(g_s.info.x) || yn >= int(g_s.info.y)) continue;
        uint dn = words[2u * (uint(yn) * g_s.info.x + uint(xn)) + 1u];
        if (dn != 0xffffffffu) sum += max(0.0, ld - log(uintBitsToFloat(dn)));
      }
      float shade = exp(-g_s.splat.w * 100.0 * sum);
      vec3 rgb = vec3(c & 0xffu, (c >> 8) & 0xffu, (c >> 16) & 0xffu) * shade;
      uvec3 q = uvec3(rgb + 0.5);
      c = q.x | (q.y << 8) | (q.z << 16) | 0xff000000u;
    }
    image[p] = c;
  }
}

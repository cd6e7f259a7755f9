// The visible image in the undistorted visible grid (the visible half of fusion stage 2):
// bilinear through the packed undistortion map with a black border (as cv::undistort), or the
// pixel itself without camera geometry (already registered images). Sampled where a pass needs
// it (the mask pass's blend, the hot pixels' blend, visibleUndistorted() on request) and never
// stored per frame: on lavapipe every full-image buffer a pass writes or reads costs about 1.3 ms
// at 1280x1024.
// The includer declares FusionParams params and defines VISIBLE_TEXELS_BINDING. The texels are
// either the decoded frame (packed RGBA8, Access::ReadTexels) or, with kVisibleRgb8, the camera's
// own rgb8/bgr8 bytes (3-byte texels, Access::ReadTexelsRgb8; rows without padding), which spares
// the decode pass.
#ifndef THERMOMAP_FUSION_VISIBLE_GLSL
#define THERMOMAP_FUSION_VISIBLE_GLSL
#include "fusion.glsl"

layout(binding = VISIBLE_TEXELS_BINDING) uniform usamplerBuffer visibleTexels;
layout(constant_id = 2) const bool kVisibleRgb8 = false;

const uint kVisibleFormatBgr8 = 2u;  // visible_decode.glsl: kFormatBgr8

uvec3 visibleRgb8(uint i) {
  uvec3 c = texelFetch(visibleTexels, int(i)).xyz;
  return params.sizes.w == kVisibleFormatBgr8 ? c.zyx : c;
}
uint visibleRgbaAt(uint i) {
  if (kVisibleRgb8) {
    uvec3 c = visibleRgb8(i);
    return c.r | (c.g << 8) | (c.b << 16) | (255u << 24);
  }
  return texelFetch(visibleTexels, int(i)).x;
}
vec3 visibleRgbAt(uint i) { return kVisibleRgb8 ? vec3(visibleRgb8(i)) : unpackRgb(texelFetch(visibleTexels, int(i)).x); }

vec3 visibleTap(ivec2 q, uvec2 size) {
  if (q.x < 0 || q.y < 0 || q.x >= int(size.x) || q.y >= int(size.y)) return vec3(0.0);
  return visibleRgbAt(uint(q.y) * size.x + uint(q.x));
}

// Output pixel `pixel` (index p) of the undistorted grid; `packed` is its undistortion map entry
// (used with camera geometry only).
uint visibleUndistorted(uint p, uint packed, uvec2 pixel, uvec2 vsize, bool geometric) {
  if (!geometric) return visibleRgbaAt(min(p, vsize.x * vsize.y - 1u));
  ivec2 base;
  vec4 w;
  bilinearTaps(unpackRelative(packed, pixel), base, w);
  precise vec3 c = visibleTap(base, vsize) * w.x + visibleTap(base + ivec2(1, 0), vsize) * w.y +
                   visibleTap(base + ivec2(0, 1), vsize) * w.z + visibleTap(base + ivec2(1, 1), vsize) * w.w;
  return packRgba(c);
}

// The four pixels p0 .. p0+3 of a quad (the four-pixel kernels); `packed` holds their map entries.
uvec4 visibleUndistortedQuad(uint p0, uvec4 packed, uvec2 vsize, bool geometric) {
  uint y = p0 / vsize.x, x = p0 - y * vsize.x;
  return uvec4(visibleUndistorted(p0, packed.x, uvec2(x, y), vsize, geometric),
               visibleUndistorted(p0 + 1u, packed.y, quadPixel(x, y, 1u, vsize.x), vsize, geometric),
               visibleUndistorted(p0 + 2u, packed.z, quadPixel(x, y, 2u, vsize.x), vsize, geometric),
               visibleUndistorted(p0 + 3u, packed.w, quadPixel(x, y, 3u, vsize.x), vsize, geometric));
}

#endif

// The visible image in the undistorted visible grid (the visible half of fusion stage 2):
// bilinear at each pixel's distorted source position with a black border (as cv::undistort), or the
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

// The visible camera's intrinsics and distortion, read from the parameters once per invocation
// (loadVisibleLens() before the pixel loop): read per pixel, they cost lavapipe more than the
// whole undistortion.
struct VisibleLens {
  vec4 focalCentre, radial, tangential;
};
VisibleLens g_lens;
void loadVisibleLens() { g_lens = VisibleLens(params.visible.focal_centre, params.visible.radial, params.visible.tangential); }

// The distorted source position of output pixel `pixel` of the undistorted grid (the visible
// camera's own K), in 1/32 pixel (cv::remap's quantisation) and clamped as clampPosition: the
// float operations of the CPU reference and of cv::initUndistortRectifyMap's model. Computed where
// it is used: on lavapipe a map of it (4 bytes a pixel) cost more to read than this arithmetic
// (the mask pass at 1280x1024: 14.4-16.0 -> 11.8-13.6 ms).
ivec2 visibleSource(uvec2 pixel, uvec2 vsize) {
  vec4 fc = g_lens.focalCentre;
  float k1 = g_lens.radial.x, k2 = g_lens.radial.y, k3 = g_lens.radial.z;
  float p1 = g_lens.tangential.x, p2 = g_lens.tangential.y;
  precise float x = (float(pixel.x) - fc.z) / fc.x;
  precise float y = (float(pixel.y) - fc.w) / fc.y;
  precise float r2 = x * x + y * y;
  precise float radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  precise float xy2 = 2.0 * x * y;
  precise float xd = x * radial + p1 * xy2 + p2 * (r2 + 2.0 * x * x);
  precise float yd = y * radial + p1 * (r2 + 2.0 * y * y) + p2 * xy2;
  precise vec2 source = vec2(fc.x * xd + fc.z, fc.y * yd + fc.w);
  if (!isFiniteBits(source.x) || !isFiniteBits(source.y)) return ivec2(-64);
  precise vec2 scaled = clamp(source, vec2(-4.0), vec2(vsize) + 4.0) * 32.0;
  return clampPosition(ivec2(roundEven(scaled)), vsize);
}

// Output pixel `pixel` (index p) of the undistorted grid.
uint visibleUndistorted(uint p, uvec2 pixel, uvec2 vsize, bool geometric) {
  if (!geometric) return visibleRgbaAt(min(p, vsize.x * vsize.y - 1u));
  ivec2 base;
  vec4 w;
  bilinearTaps(visibleSource(pixel, vsize), base, w);
  precise vec3 c = visibleTap(base, vsize) * w.x + visibleTap(base + ivec2(1, 0), vsize) * w.y +
                   visibleTap(base + ivec2(0, 1), vsize) * w.z + visibleTap(base + ivec2(1, 1), vsize) * w.w;
  return packRgba(c);
}

// The four pixels p0 .. p0+3 of a quad (the four-pixel kernels).
uvec4 visibleUndistortedQuad(uint p0, uvec2 vsize, bool geometric) {
  uint y = p0 / vsize.x, x = p0 - y * vsize.x;
  return uvec4(visibleUndistorted(p0, uvec2(x, y), vsize, geometric),
               visibleUndistorted(p0 + 1u, quadPixel(x, y, 1u, vsize.x), vsize, geometric),
               visibleUndistorted(p0 + 2u, quadPixel(x, y, 2u, vsize.x), vsize, geometric),
               visibleUndistorted(p0 + 3u, quadPixel(x, y, 3u, vsize.x), vsize, geometric));
}

#endif

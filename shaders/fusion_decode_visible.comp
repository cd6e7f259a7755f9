#version 460
// Fusion stage 0: the visible frame's raw bytes (mono8, rgb8, bgr8, bayer_rggb8) to packed RGBA8.
// Bayer: bilinear demosaic (averages of the 2 or 4 nearest samples of each missing colour, as
// OpenCV's default); the outermost pixels replicate the raw image.
#extension GL_GOOGLE_include_directive : require
#include "fusion.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Raw { uint raw[]; };
layout(std430, binding = 1) writeonly buffer Rgba { uint rgba[]; };
layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint stride;  // bytes per row
  uint format;
} pc;

uint byteAt(uint i) { return (raw[i >> 2] >> ((i & 3u) * 8u)) & 255u; }
uint bayerAt(int x, int y) {
  x = clamp(x, 0, int(pc.width) - 1);
  y = clamp(y, 0, int(pc.height) - 1);
  return byteAt(uint(y) * pc.stride + uint(x));
}

uvec3 demosaicRggb(int x, int y) {
  uint c = bayerAt(x, y);
  uint cross4 = (bayerAt(x - 1, y) + bayerAt(x + 1, y) + bayerAt(x, y - 1) + bayerAt(x, y + 1) + 2u) >> 2;
  uint diag4 = (bayerAt(x - 1, y - 1) + bayerAt(x + 1, y - 1) + bayerAt(x - 1, y + 1) + bayerAt(x + 1, y + 1) + 2u) >> 2;
  uint horiz = (bayerAt(x - 1, y) + bayerAt(x + 1, y) + 1u) >> 1;
  uint vert = (bayerAt(x, y - 1) + bayerAt(x, y + 1) + 1u) >> 1;
  bool evenRow = (y & 1) == 0, evenCol = (x & 1) == 0;
  if (evenRow && evenCol) return uvec3(c, cross4, diag4);   // R
  if (!evenRow && !evenCol) return uvec3(diag4, cross4, c); // B
  if (evenRow) return uvec3(horiz, c, vert);                // G in an R row
  return uvec3(vert, c, horiz);                             // G in a B row
}

void main() {
  uint total = pc.width * pc.height;
  for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
    uint y = p / pc.width, x = p - y * pc.width;
    uvec3 c;
    if (pc.format == kFormatBayerRggb8) {
      c = demosaicRggb(int(x), int(y));
    } else if (pc.format == kFormatGray8) {
      uint g = byteAt(y * pc.stride + x);
      c = uvec3(g);
    } else {
      uint b = y * pc.stride + 3u * x;
      c = uvec3(byteAt(b), byteAt(b + 1u), byteAt(b + 2u));
      if (pc.format == kFormatBgr8) c = c.bgr;
    }
    rgba[p] = c.r | (c.g << 8) | (c.b << 16) | (255u << 24);
  }
}

#version 460
// Fusion stage 0: the visible frame's raw bytes (mono8, rgb8, bgr8, bayer_rggb8) to packed RGBA8.
// mono8, rgb8 and bgr8 rows are decoded four pixels per invocation from whole words when the row
// stride allows it. Bayer: bilinear demosaic (averages of the 2 or 4 nearest samples of each
// missing colour, as OpenCV's default); the outermost pixels replicate the raw image.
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

uint pack(uvec3 c) { return c.r | (c.g << 8) | (c.b << 16) | (255u << 24); }

void decodePixel(uint x, uint y) {
  uvec3 c;
  if (pc.format == kFormatBayerRggb8) {
    c = demosaicRggb(int(x), int(y));
  } else if (pc.format == kFormatGray8) {
    c = uvec3(byteAt(y * pc.stride + x));
  } else {
    uint b = y * pc.stride + 3u * x;
    c = uvec3(byteAt(b), byteAt(b + 1u), byteAt(b + 2u));
    if (pc.format == kFormatBgr8) c = c.bgr;
  }
  rgba[y * pc.width + x] = pack(c);
}

void main() {
  bool quads = pc.format != kFormatBayerRggb8 && (pc.stride & 3u) == 0u;
  if (!quads) {
    uint total = pc.width * pc.height;
    for (uint p = gl_GlobalInvocationID.x; p < total; p += gridStride()) {
      uint y = p / pc.width;
      decodePixel(p - y * pc.width, y);
    }
    return;
  }
  // Four pixels per invocation: 1 word (mono8) or 3 words (rgb8/bgr8) of a row.
  uint quadsPerRow = (pc.width + 3u) / 4u;
  uint total = quadsPerRow * pc.height;
  for (uint q = gl_GlobalInvocationID.x; q < total; q += gridStride()) {
    uint y = q / quadsPerRow, x0 = (q - y * quadsPerRow) * 4u;
    if (x0 + 4u > pc.width) {
      for (uint x = x0; x < pc.width; ++x) decodePixel(x, y);
      continue;
    }
    uint out0 = y * pc.width + x0;
    if (pc.format == kFormatGray8) {
      uint w = raw[(y * pc.stride + x0) >> 2];
      for (uint i = 0u; i < 4u; ++i) rgba[out0 + i] = pack(uvec3((w >> (8u * i)) & 255u));
      continue;
    }
    uint first = (y * pc.stride + 3u * x0) >> 2;  // 12 bytes, word aligned since x0 % 4 == 0
    uint w0 = raw[first], w1 = raw[first + 1u], w2 = raw[first + 2u];
    uvec3 c0 = uvec3(w0 & 255u, (w0 >> 8) & 255u, (w0 >> 16) & 255u);
    uvec3 c1 = uvec3(w0 >> 24, w1 & 255u, (w1 >> 8) & 255u);
    uvec3 c2 = uvec3((w1 >> 16) & 255u, w1 >> 24, w2 & 255u);
    uvec3 c3 = uvec3((w2 >> 8) & 255u, (w2 >> 16) & 255u, w2 >> 24);
    if (pc.format == kFormatBgr8) {
      c0 = c0.bgr;
      c1 = c1.bgr;
      c2 = c2.bgr;
      c3 = c3.bgr;
    }
    rgba[out0] = pack(c0);
    rgba[out0 + 1u] = pack(c1);
    rgba[out0 + 2u] = pack(c2);
    rgba[out0 + 3u] = pack(c3);
  }
}

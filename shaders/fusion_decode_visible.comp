#version 460
// Fusion stage 0: the visible frame's raw bytes (mono8, rgb8, bgr8, bayer_rggb8) to packed RGBA8.
// mono8, rgb8 and bgr8 rows are decoded four pixels per invocation from whole words when the row
// stride allows it. Bayer: bilinear demosaic (averages of the 2 or 4 nearest samples of each
// missing colour, as OpenCV's default); the outermost pixels replicate the raw image; four pixels
// per invocation away from the border when width and stride are multiples of 4.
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

uint pack(uvec3 c) { return c.r | (c.g << 8) | (c.b << 16) | (255u << 24); }

// The same demosaic from the 3 x 3 neighbourhood n (row-major, the pixel at n[4]).
uvec3 demosaicFrom(uint n0, uint n1, uint n2, uint n3, uint n4, uint n5, uint n6, uint n7, uint n8, bool evenRow,
                   bool evenCol) {
  uint cross4 = (n3 + n5 + n1 + n7 + 2u) >> 2;
  uint diag4 = (n0 + n2 + n6 + n8 + 2u) >> 2;
  uint horiz = (n3 + n5 + 1u) >> 1;
  uint vert = (n1 + n7 + 1u) >> 1;
  if (evenRow && evenCol) return uvec3(n4, cross4, diag4);
  if (!evenRow && !evenCol) return uvec3(diag4, cross4, n4);
  if (evenRow) return uvec3(horiz, n4, vert);
  return uvec3(vert, n4, horiz);
}

uvec3 demosaicRggb(int x, int y) {
  return demosaicFrom(bayerAt(x - 1, y - 1), bayerAt(x, y - 1), bayerAt(x + 1, y - 1), bayerAt(x - 1, y), bayerAt(x, y),
                      bayerAt(x + 1, y), bayerAt(x - 1, y + 1), bayerAt(x, y + 1), bayerAt(x + 1, y + 1), (y & 1) == 0,
                      (x & 1) == 0);
}

// Bytes x0-1 .. x0+4 of a row from three words (x0 a multiple of 4, inside the row).
void rowBytes(uint rowStart, uint x0, out uint b[6]) {
  uint a = raw[(rowStart + x0 - 4u) >> 2], m = raw[(rowStart + x0) >> 2], c = raw[(rowStart + x0 + 4u) >> 2];
  b[0] = a >> 24;
  b[1] = m & 255u;
  b[2] = (m >> 8) & 255u;
  b[3] = (m >> 16) & 255u;
  b[4] = m >> 24;
  b[5] = c & 255u;
}

// Four Bayer pixels of a row away from the image border: nine word reads instead of 52 bytes.
void demosaicQuad(uint x0, uint y) {
  uint up[6], mid[6], down[6];
  rowBytes((y - 1u) * pc.stride, x0, up);
  rowBytes(y * pc.stride, x0, mid);
  rowBytes((y + 1u) * pc.stride, x0, down);
  bool evenRow = (y & 1u) == 0u;
  uint out0 = y * pc.width + x0;
  for (int i = 0; i < 4; ++i)
    rgba[out0 + uint(i)] = pack(demosaicFrom(up[i], up[i + 1], up[i + 2], mid[i], mid[i + 1], mid[i + 2], down[i],
                                             down[i + 1], down[i + 2], evenRow, (i & 1) == 0));
}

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
  if (pc.format == kFormatBayerRggb8 && (pc.stride & 3u) == 0u && (pc.width & 3u) == 0u) {
    uint quadsPerRow = pc.width / 4u, total = quadsPerRow * pc.height;
    for (uint q = gl_GlobalInvocationID.x; q < total; q += gridStride()) {
      uint y = q / quadsPerRow, x0 = (q - y * quadsPerRow) * 4u;
      if (x0 >= 4u && x0 + 4u < pc.width && y >= 1u && y + 1u < pc.height) {
        demosaicQuad(x0, y);
      } else {
        for (uint x = x0; x < x0 + 4u; ++x) decodePixel(x, y);
      }
    }
    return;
  }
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

#version 460
// Fusion stage 0: the visible frame's raw bytes (mono8, rgb8, bgr8, bayer_rggb8) to packed RGBA8
// (visible_decode.glsl decodes a pixel). mono8, rgb8 and bgr8 rows are decoded four pixels per
// invocation from whole words when the row stride allows it; Bayer four pixels per invocation
// away from the border when width and stride are multiples of 4.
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
uint visibleWord(uint i) { return raw[i]; }
#include "visible_decode.glsl"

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
    rgba[out0 + uint(i)] = packRgba8(demosaicFrom(up[i], up[i + 1], up[i + 2], mid[i], mid[i + 1], mid[i + 2],
                                                  down[i], down[i + 1], down[i + 2], evenRow, (i & 1) == 0));
}

void decodePixel(uint x, uint y) {
  rgba[y * pc.width + x] = packRgba8(visiblePixel(x, y, pc.width, pc.height, pc.stride, pc.format));
}

void main() {
  if (pc.format == kFormatBayerRggb8 && (pc.stride & 3u) == 0u && (pc.width & 3u) == 0u) {
    uint quadsPerRow = pc.width / 4u, total = quadsPerRow * pc.height;
    ItemRange qItems = itemRange(total);
    for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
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
    ItemRange pItems = itemRange(total);
    for (uint p = pItems.first; p < pItems.end; p += pItems.step) {
      uint y = p / pc.width;
      decodePixel(p - y * pc.width, y);
    }
    return;
  }
  // Four pixels per invocation: 1 word (mono8) or 3 words (rgb8/bgr8) of a row.
  uint quadsPerRow = (pc.width + 3u) / 4u;
  uint total = quadsPerRow * pc.height;
  ItemRange qItems = itemRange(total);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    uint y = q / quadsPerRow, x0 = (q - y * quadsPerRow) * 4u;
    if (x0 + 4u > pc.width) {
      for (uint x = x0; x < pc.width; ++x) decodePixel(x, y);
      continue;
    }
    uint out0 = y * pc.width + x0;
    if (pc.format == kFormatGray8) {
      uint w = raw[(y * pc.stride + x0) >> 2];
      for (uint i = 0u; i < 4u; ++i) rgba[out0 + i] = packRgba8(uvec3((w >> (8u * i)) & 255u));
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
    rgba[out0] = packRgba8(c0);
    rgba[out0 + 1u] = packRgba8(c1);
    rgba[out0 + 2u] = packRgba8(c2);
    rgba[out0 + 3u] = packRgba8(c3);
  }
}

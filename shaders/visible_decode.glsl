// A visible frame's pixels from its raw bytes (mono8, rgb8, bgr8, bayer_rggb8), for the fusion's
// decode kernel and for the colouriser, which samples raw frames where it needs them instead of
// decoding every pixel. Bayer: bilinear demosaic (averages of the 2 or 4 nearest samples of each
// missing colour, as OpenCV's default); the outermost pixels replicate the raw image.
// The includer defines uint visibleWord(uint i), word i of the frame, before including.
#ifndef THERMOMAP_VISIBLE_DECODE_GLSL
#define THERMOMAP_VISIBLE_DECODE_GLSL

// gpu/visible_format.hpp: visibleFormatCode()
const uint kFormatGray8 = 0u;
const uint kFormatRgb8 = 1u;
const uint kFormatBgr8 = 2u;
const uint kFormatBayerRggb8 = 3u;

uint visibleByte(uint i) { return (visibleWord(i >> 2) >> ((i & 3u) * 8u)) & 255u; }

uint packRgba8(uvec3 c) { return c.r | (c.g << 8) | (c.b << 16) | (255u << 24); }

// The demosaic of a pixel from its 3 x 3 neighbourhood n (row-major, the pixel at n[4]).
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

uint bayerAt(int x, int y, uint width, uint height, uint stride) {
  x = clamp(x, 0, int(width) - 1);
  y = clamp(y, 0, int(height) - 1);
  return visibleByte(uint(y) * stride + uint(x));
}

uvec3 demosaicRggb(int x, int y, uint w, uint h, uint s) {
  return demosaicFrom(bayerAt(x - 1, y - 1, w, h, s), bayerAt(x, y - 1, w, h, s), bayerAt(x + 1, y - 1, w, h, s),
                      bayerAt(x - 1, y, w, h, s), bayerAt(x, y, w, h, s), bayerAt(x + 1, y, w, h, s),
                      bayerAt(x - 1, y + 1, w, h, s), bayerAt(x, y + 1, w, h, s), bayerAt(x + 1, y + 1, w, h, s),
                      (y & 1) == 0, (x & 1) == 0);
}

// Pixel (x, y) of a frame of `width` x `height` pixels with rows `stride` bytes apart.
uvec3 visiblePixel(uint x, uint y, uint width, uint height, uint stride, uint format) {
  if (format == kFormatBayerRggb8) return demosaicRggb(int(x), int(y), width, height, stride);
  if (format == kFormatGray8) return uvec3(visibleByte(y * stride + x));
  uint b = y * stride + 3u * x;
  uvec3 c = uvec3(visibleByte(b), visibleByte(b + 1u), visibleByte(b + 2u));
  return format == kFormatBgr8 ? c.bgr : c;
}

// Byte pos (0..11) of three consecutive words.
uint byteOfWords(uint w0, uint w1, uint w2, uint pos) {
  uint w = pos < 4u ? w0 : (pos < 8u ? w1 : w2);
  return (w >> ((pos & 3u) * 8u)) & 255u;
}

// Pixels (xa, y) and (xb, y) of a mono8, rgb8 or bgr8 row, xb = xa or xa + 1, as packed RGBA8:
// what a bilinear sample reads, from the (at most three) words that hold both instead of a word
// per byte (storage reads are what costs on CPU drivers).
uvec2 visiblePixelPair(uint xa, uint xb, uint y, uint stride, uint format) {
  uint bpp = format == kFormatGray8 ? 1u : 3u;
  uint b = y * stride + bpp * xa;
  uint first = b >> 2, last = (b + bpp * (xb - xa + 1u) - 1u) >> 2;
  uint w0 = visibleWord(first);
  uint w1 = last > first ? visibleWord(first + 1u) : 0u;
  uint w2 = last > first + 1u ? visibleWord(first + 2u) : 0u;
  uint o = b & 3u, o2 = o + bpp * (xb - xa);
  if (bpp == 1u) return uvec2(packRgba8(uvec3(byteOfWords(w0, w1, w2, o))), packRgba8(uvec3(byteOfWords(w0, w1, w2, o2))));
  uvec3 a = uvec3(byteOfWords(w0, w1, w2, o), byteOfWords(w0, w1, w2, o + 1u), byteOfWords(w0, w1, w2, o + 2u));
  uvec3 c = uvec3(byteOfWords(w0, w1, w2, o2), byteOfWords(w0, w1, w2, o2 + 1u), byteOfWords(w0, w1, w2, o2 + 2u));
  return format == kFormatBgr8 ? uvec2(packRgba8(a.bgr), packRgba8(c.bgr)) : uvec2(packRgba8(a), packRgba8(c));
}

#endif

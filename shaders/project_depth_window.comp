#version 460
// The colouriser's occlusion window: the minimum of the nearest-depth image over a
// (2r+1) x (2r+1) pixel square (pixels outside the image left out), as two 1D passes (rows into
// dst, then dst's columns back into the depth image), four pixels per invocation (the image width
// is a multiple of 4, r <= 4). The visibility test then reads one word per point instead of
// (2r+1)^2, and an image pass reads in order where points read at random.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Src { uvec4 src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uvec4 dst[]; };
layout(push_constant) uniform Push {
  uint width4, height, radius;  // width / 4
  uint columns;                 // 0: along rows, 1: along columns
} pc;

void main() {
  uint n = pc.width4 * pc.height;
  int r = int(pc.radius);
  const uvec4 kEmpty = uvec4(0xffffffffu);
  ItemRange qItems = itemRange(n);
  for (uint q = qItems.first; q < qItems.end; q += qItems.step) {
    // Row and group of four by a float division (CPU drivers have no vector integer division),
    // corrected by one row either way: exact for any image.
    int y = int(float(q) / float(pc.width4));
    int x4 = int(q) - y * int(pc.width4);
    if (x4 < 0) { --y; x4 += int(pc.width4); }
    else if (x4 >= int(pc.width4)) { ++y; x4 -= int(pc.width4); }
    uvec4 m = kEmpty;
    if (pc.columns == 0u) {
      uvec4 a = x4 > 0 ? src[q - 1u] : kEmpty, b = src[q], c = x4 + 1 < int(pc.width4) ? src[q + 1u] : kEmpty;
      uint v[12] = uint[12](a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w, c.x, c.y, c.z, c.w);
      for (int d = -4; d <= 4; ++d)
        if (abs(d) <= r) m = min(m, uvec4(v[4 + d], v[5 + d], v[6 + d], v[7 + d]));
    } else {
      for (int d = -r; d <= r; ++d) {
        int yy = y + d;
        if (yy >= 0 && yy < int(pc.height)) m = min(m, src[uint(yy) * pc.width4 + uint(x4)]);
      }
    }
    dst[q] = m;
  }
}

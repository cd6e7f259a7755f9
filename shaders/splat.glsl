// Point splatting (gpu/renderer.hpp). Per pixel two words: [2p] colour (RGBA8), [2p+1] depth
// bits: as one little-endian uint64 (depth << 32 | colour) for the 64-bit atomicMin path, as two
// uints for the 32-bit two-pass path (SPLAT_PASS 1: min depth, SPLAT_PASS 2: min colour at it).
// The CPU reference is tests/reference/splat.cpp.
#include "common.glsl"

layout(local_size_x_id = 0) in;

struct SplatParams {
  mat4 T_V_W;
  vec4 proj;    // focal cx cy orthographic
  vec4 splat;   // size (m), max radius (px), near, edl strength
  uvec4 info;   // width height count sections
  vec4 sections[4];
  uvec4 background;
};

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Params { SplatParams S; };
// The parameters, read once per invocation (loadSplatParams() first in main): read per point or
// pixel, CPU drivers load them lane by lane.
SplatParams g_s;
void loadSplatParams() { g_s = S; }

// Pixel centre, depth and radius of point i; false when clipped or behind.
bool splatOf(uint i, out ivec2 centre, out float depth, out int radius, out uint colour) {
  vec4 p = points[i];
  centre = ivec2(0);
  depth = 0.0;
  radius = 0;
  colour = floatBitsToUint(p.w);
  for (uint k = 0u; k < g_s.info.w; ++k) {
    precise float side = ((g_s.sections[k].x * p.x + g_s.sections[k].y * p.y) + g_s.sections[k].z * p.z) + g_s.sections[k].w;
    if (side < 0.0) return false;
  }
  mat4 M = g_s.T_V_W;
  precise float xv = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
  precise float yv = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
  precise float zv = ((M[0][2] * p.x + M[1][2] * p.y) + M[2][2] * p.z) + M[3][2];
  if (!(zv > g_s.splat.z) || !isFiniteBits(xv) || !isFiniteBits(yv)) return false;
  bool ortho = g_s.proj.w != 0.0;
  precise float u = ortho ? g_s.proj.x * xv + g_s.proj.y : g_s.proj.x * (xv / zv) + g_s.proj.y;
  precise float v = ortho ? g_s.proj.x * yv + g_s.proj.z : g_s.proj.x * (yv / zv) + g_s.proj.z;
  precise float r = ortho ? g_s.splat.x * g_s.proj.x * 0.5 : g_s.splat.x * g_s.proj.x * 0.5 / zv;
  if (!(abs(u) < 1e6 && abs(v) < 1e6)) return false;
  centre = ivec2(floor(u + 0.5), floor(v + 0.5));
  radius = int(min(floor(r + 0.5), g_s.splat.y));
  depth = zv;
  return true;
}

#define FOR_EACH_COVERED_PIXEL(I, BODY)                                                     \
  {                                                                                         \
    ivec2 c_;                                                                               \
    float depth;                                                                            \
    int r_;                                                                                 \
    uint colour;                                                                            \
    if (splatOf(I, c_, depth, r_, colour)) {                                                \
      int W_ = int(g_s.info.x), H_ = int(g_s.info.y);                                       \
      if (c_.x + r_ >= 0 && c_.y + r_ >= 0 && c_.x - r_ < W_ && c_.y - r_ < H_)             \
        for (int dy = -r_; dy <= r_; ++dy)                                                  \
          for (int dx = -r_; dx <= r_; ++dx) {                                              \
            int x_ = c_.x + dx, y_ = c_.y + dy;                                             \
            if (dx * dx + dy * dy > r_ * r_ + r_ || x_ < 0 || y_ < 0 || x_ >= W_ || y_ >= H_) \
              continue;                                                                     \
            uint pixel = uint(y_) * g_s.info.x + uint(x_);                                  \
            BODY                                                                            \
          }                                                                                 \
    }                                                                                       \
  }

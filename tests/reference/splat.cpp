#include "reference/splat.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "gpu/renderer_types.hpp"

namespace thermomap::reference {

namespace {

bool finiteBits(float x) { return (std::bit_cast<std::uint32_t>(x) & 0x7f800000u) != 0x7f800000u; }

constexpr std::uint32_t kNoDepth = 0xffffffffu;
std::uint32_t depthBits(std::uint64_t word) { return std::uint32_t(word >> 32); }

// Mirrors shaders/splat_resolve.comp's eye-dome lighting: the pixel darkened by
// exp(-100 strength * sum over its covered 4-neighbours of max(0, log depth - log their depth)).
std::uint32_t eyeDomeLit(const std::vector<std::uint64_t>& frame, int W, int H, int x, int y, float strength) {
  const std::uint64_t word = frame[std::size_t(y) * W + x];
  const float ld = std::log(std::bit_cast<float>(depthBits(word)));
  float sum = 0.0f;
  constexpr int offs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (const auto& o : offs) {
    const int xn = x + o[0], yn = y + o[1];
    if (xn < 0 || yn < 0 || xn >= W || yn >= H) continue;
    const std::uint32_t dn = depthBits(frame[std::size_t(yn) * W + xn]);
    if (dn != kNoDepth) sum += std::max(0.0f, ld - std::log(std::bit_cast<float>(dn)));
  }
  const float shade = std::exp(-strength * 100.0f * sum);
  const std::uint32_t c = std::uint32_t(word);
  const auto channel = [&](int k) { return std::uint32_t(float((c >> (8 * k)) & 0xffu) * shade + 0.5f); };
  return channel(0) | (channel(1) << 8) | (channel(2) << 16) | 0xff000000u;
}

}  // namespace

// Mirrors splatOf() and FOR_EACH_COVERED_PIXEL in shaders/splat.glsl.
std::vector<std::uint32_t> renderSplats(const std::vector<glm::vec4>& points, const gpu::RenderView& view) {
  const gpu::SplatParams S = gpu::toSplatParams(view, points.size());
  const int W = int(S.info.x), H = int(S.info.y);
  std::vector<std::uint64_t> frame(std::size_t(W) * H, ~0ull);
  for (const glm::vec4& p : points) {
    bool clipped = false;
    for (std::uint32_t k = 0; k < S.info.w; ++k) {
      const glm::vec4& s = S.sections[k];
      const float side = ((s.x * p.x + s.y * p.y) + s.z * p.z) + s.w;
      clipped = clipped || side < 0.0f;
    }
    if (clipped) continue;
    const glm::mat4& M = S.T_V_W;
    const float xv = ((M[0][0] * p.x + M[1][0] * p.y) + M[2][0] * p.z) + M[3][0];
    const float yv = ((M[0][1] * p.x + M[1][1] * p.y) + M[2][1] * p.z) + M[3][1];
    const float zv = ((M[0][2] * p.x + M[1][2] * p.y) + M[2][2] * p.z) + M[3][2];
    if (!(zv > S.splat.z) || !finiteBits(xv) || !finiteBits(yv)) continue;
    const bool ortho = S.proj.w != 0.0f;
    const float u = ortho ? S.proj.x * xv + S.proj.y : S.proj.x * (xv / zv) + S.proj.y;
    const float v = ortho ? S.proj.x * yv + S.proj.z : S.proj.x * (yv / zv) + S.proj.z;
    const float r = ortho ? S.splat.x * S.proj.x * 0.5f : S.splat.x * S.proj.x * 0.5f / zv;
    if (!(std::abs(u) < 1e6f && std::abs(v) < 1e6f)) continue;
    const int cx = int(std::floor(u + 0.5f)), cy = int(std::floor(v + 0.5f));
    const int rad = int(std::min(std::floor(r + 0.5f), S.splat.y));
    const std::uint64_t word = (std::uint64_t(std::bit_cast<std::uint32_t>(zv)) << 32) | std::bit_cast<std::uint32_t>(p.w);
    for (int dy = -rad; dy <= rad; ++dy)
      for (int dx = -rad; dx <= rad; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (dx * dx + dy * dy > rad * rad + rad || x < 0 || y < 0 || x >= W || y >= H) continue;
        std::uint64_t& f = frame[std::size_t(y) * W + x];
        f = std::min(f, word);
      }
  }
  // The resolve pass.
  const float edl = S.splat.w;
  std::vector<std::uint32_t> image(frame.size());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = std::size_t(y) * W + x;
      if (depthBits(frame[i]) == kNoDepth) image[i] = S.background.x;
      else if (edl > 0.0f) image[i] = eyeDomeLit(frame, W, H, x, y, edl);
      else image[i] = std::uint32_t(frame[i]) | 0xff000000u;
    }
  return image;
}

}  // namespace thermomap::reference

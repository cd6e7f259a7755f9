#include "reference/deblur.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "gpu/thermal_deblur.hpp"

namespace thermomap::reference {
namespace {

bool finiteBits(float x) { return (std::bit_cast<std::uint32_t>(x) & 0x7f800000u) != 0x7f800000u; }

}  // namespace

float temperatureAt(const std::vector<float>& T, int px, int py, int W, int H, const std::vector<float>& kernel) {
  const float own = T[std::size_t(py) * std::size_t(W) + std::size_t(px)];
  const int R = kernel.empty() ? 0 : gpu::deblurKernelRadius(kernel);
  if (R == 0 || !finiteBits(own)) return own;
  if (px >= R && py >= R && px + R < W && py + R < H) {  // the symmetric grouping of the shader
    const auto at = [&](int x, int y) { return T[std::size_t(y) * std::size_t(W) + std::size_t(x)]; };
    float grouped = 0;
    for (int dy = 0; dy <= R; ++dy)
      for (int dx = 0; dx <= R; ++dx) {
        float mirrored = at(px + dx, py - dy);
        if (dx > 0) mirrored += at(px - dx, py - dy);
        if (dy > 0) mirrored += at(px + dx, py + dy);
        if (dx > 0 && dy > 0) mirrored += at(px - dx, py + dy);
        grouped += kernel[std::size_t(dy * (R + 1) + dx)] * mirrored;
      }
    if (finiteBits(grouped)) return grouped / gpu::deblurKernelSum(kernel);
  }
  float sum = 0, wsum = 0;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      const std::size_t y = std::size_t(std::clamp(py + dy, 0, H - 1)), x = std::size_t(std::clamp(px + dx, 0, W - 1));
      const float v = T[y * std::size_t(W) + x];
      if (finiteBits(v)) {
        const float w = kernel[std::size_t(std::abs(dy) * (R + 1) + std::abs(dx))];
        sum += w * v;
        wsum += w;
      }
    }
  if (!(wsum > 0.25f)) return own;  // only the negative lobes left
  return sum / wsum;
}

std::vector<float> deblurImage(const std::vector<float>& T, int W, int H, const std::vector<float>& kernel) {
  std::vector<float> out(T.size());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) out[std::size_t(y) * std::size_t(W) + std::size_t(x)] = temperatureAt(T, x, y, W, H, kernel);
  return out;
}

}  // namespace thermomap::reference

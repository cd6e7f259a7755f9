#include "gpu/thermal_deblur.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "gpu/error.hpp"

namespace thermomap::gpu {

std::vector<float> thermalDeblurKernel(double sigmaPx, int iterations) {
  if (!std::isfinite(sigmaPx) || sigmaPx < 0)
    throw GpuError("thermal deblur: blur sigma must be a finite number of pixels >= 0, got " + std::to_string(sigmaPx));
  if (iterations < 0) throw GpuError("thermal deblur: iterations must be >= 0, got " + std::to_string(iterations));
  if (sigmaPx == 0 || iterations == 0) return {1.0f};
  // The Gaussian's taps, then the steps on an impulse in a field wide enough for every step's
  // spread (zero outside: the response of an unbounded image).
  const int g = std::max(1, int(std::ceil(3 * sigmaPx)));
  std::vector<double> taps(std::size_t(2 * g + 1));
  double sum = 0;
  for (int i = -g; i <= g; ++i) sum += (taps[std::size_t(i + g)] = std::exp(-0.5 * i * i / (sigmaPx * sigmaPx)));
  for (double& t : taps) t /= sum;
  const int n = 2 * (g * iterations + kMaxDeblurRadius) + 1, c = n / 2;
  const auto at = [n](int x, int y) { return std::size_t(y) * std::size_t(n) + std::size_t(x); };
  std::vector<double> impulse(std::size_t(n) * std::size_t(n), 0.0), f, rows(impulse.size()), blurred(impulse.size());
  impulse[at(c, c)] = 1;
  f = impulse;
  for (int it = 0; it < iterations; ++it) {
    for (int pass = 0; pass < 2; ++pass) {
      const std::vector<double>& src = pass == 0 ? f : rows;
      std::vector<double>& dst = pass == 0 ? rows : blurred;
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          double acc = 0;
          for (int i = -g; i <= g; ++i) {
            const int xx = pass == 0 ? x + i : x, yy = pass == 1 ? y + i : y;
            if (xx >= 0 && yy >= 0 && xx < n && yy < n) acc += taps[std::size_t(i + g)] * src[at(xx, yy)];
          }
          dst[at(x, y)] = acc;
        }
    }
    for (std::size_t i = 0; i < f.size(); ++i) f[i] += impulse[i] - blurred[i];
  }
  double mass = 0;
  for (double v : f) mass += std::abs(v);
  int radius = 1;
  for (; radius < kMaxDeblurRadius; ++radius) {
    double inside = 0;
    for (int y = c - radius; y <= c + radius; ++y)
      for (int x = c - radius; x <= c + radius; ++x) inside += std::abs(f[at(x, y)]);
    if (inside >= (1 - 1e-3) * mass) break;
  }
  double kept = 0;
  for (int y = -radius; y <= radius; ++y)
    for (int x = -radius; x <= radius; ++x) kept += f[at(c + x, c + y)];
  std::vector<float> quadrant;
  for (int dy = 0; dy <= radius; ++dy)
    for (int dx = 0; dx <= radius; ++dx) quadrant.push_back(float(f[at(c + dx, c + dy)] / kept));
  return quadrant;
}

int deblurKernelRadius(const std::vector<float>& quadrant) {
  const int side = int(std::lround(std::sqrt(double(quadrant.size()))));
  if (side < 1 || side > kMaxDeblurRadius + 1 || std::size_t(side * side) != quadrant.size())
    throw GpuError("thermal deblur: a kernel quadrant of " + std::to_string(quadrant.size()) +
                   " taps is no square of side 1.." + std::to_string(kMaxDeblurRadius + 1));
  return side - 1;
}

float deblurKernelSum(const std::vector<float>& quadrant) {
  const int r = deblurKernelRadius(quadrant);
  float sum = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) sum += quadrant[std::size_t(std::abs(dy) * (r + 1) + std::abs(dx))];
  return sum;
}

}  // namespace thermomap::gpu

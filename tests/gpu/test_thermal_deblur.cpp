// The thermal deblur kernel (gpu/thermal_deblur.hpp): its shape, and what it is for: a
// temperature edge blurred by the lens' Gaussian comes back sharp where it is sampled. The GPU
// side (the colouriser's temperature samples through the kernel) is compared with the CPU
// reference in test_voxel_map.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "gpu/error.hpp"
#include "gpu/thermal_deblur.hpp"
#include "reference/deblur.hpp"

namespace thermomap::gpu {
namespace {

// The lens model of the simulator: a separable Gaussian (radius ceil(3 sigma)) with clamped edges.
std::vector<float> gaussianBlur(const std::vector<float>& image, int w, int h, double sigma) {
  const int r = int(std::ceil(3 * sigma));
  std::vector<double> taps;
  double total = 0;
  for (int i = 0; i <= r; ++i) total += (i ? 2 : 1) * taps.emplace_back(std::exp(-0.5 * i * i / (sigma * sigma)));
  for (double& t : taps) t /= total;
  std::vector<float> rows(image.size()), out(image.size());
  for (int pass = 0; pass < 2; ++pass)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double acc = 0;
        for (int i = -r; i <= r; ++i) {
          const int xx = pass == 0 ? std::clamp(x + i, 0, w - 1) : x, yy = pass == 1 ? std::clamp(y + i, 0, h - 1) : y;
          acc += taps[std::size_t(std::abs(i))] * double((pass == 0 ? image : rows)[std::size_t(yy * w + xx)]);
        }
        (pass == 0 ? rows : out)[std::size_t(y * w + x)] = float(acc);
      }
  return out;
}

TEST(ThermalDeblur, ABlurredEdgeComesBackSharp) {
  const int w = 96, h = 32;
  const double sigma = 0.7;
  std::vector<float> sharp(std::size_t(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) sharp[std::size_t(y * w + x)] = x < w / 2 ? 20.0f : 35.0f;  // shade and sun
  const std::vector<float> blurred = gaussianBlur(sharp, w, h, sigma);
  for (int iterations : {4, 8}) {
    SCOPED_TRACE(iterations);
    const std::vector<float> restored = reference::deblurImage(blurred, w, h, thermalDeblurKernel(sigma, iterations));
    for (int x : {w / 2 - 1, w / 2}) {  // the two columns at the edge
      const std::size_t p = std::size_t(10 * w + x);
      SCOPED_TRACE("column " + std::to_string(x));
      EXPECT_GT(std::abs(blurred[p] - sharp[p]), 3.0f);   // the lens mixes the two sides by a quarter
      EXPECT_LT(std::abs(restored[p] - sharp[p]), 1.0f);  // within 1 K again
    }
    double maxError = 0;
    for (std::size_t i = 0; i < sharp.size(); ++i) maxError = std::max(maxError, double(std::abs(restored[i] - sharp[i])));
    EXPECT_LT(maxError, 1.5) << "ringing";
    // Flat regions keep their temperature (unit sum).
    EXPECT_NEAR(restored[std::size_t(10 * w + 5)], 20.0f, 1e-3f);
    EXPECT_NEAR(restored[std::size_t(10 * w + w - 5)], 35.0f, 1e-3f);
  }
}

TEST(ThermalDeblur, InvalidPixelsStayInvalidAndDropOutOfTheirNeighbours) {
  const int w = 16, h = 16;
  std::vector<float> image(std::size_t(w * h), 25.0f);
  image[std::size_t(8 * w + 8)] = std::nanf("");
  const std::vector<float> out = reference::deblurImage(image, w, h, thermalDeblurKernel(0.7, 8));
  EXPECT_TRUE(std::isnan(out[std::size_t(8 * w + 8)]));
  for (std::size_t i = 0; i < out.size(); ++i)
    if (i != std::size_t(8 * w + 8)) {
      ASSERT_NEAR(out[i], 25.0f, 1e-3f) << i;  // renormalised: still flat
    }
}

TEST(ThermalDeblur, KernelShapeAndBadSettings) {
  // Unit sum over the whole window, a sharpening centre with negative neighbours; more steps, a
  // stronger kernel.
  for (int iterations : {1, 4, 8}) {
    SCOPED_TRACE(iterations);
    const std::vector<float> q = thermalDeblurKernel(0.7, iterations);
    const int r = deblurKernelRadius(q);
    EXPECT_GE(r, 1);
    EXPECT_LE(r, kMaxDeblurRadius);
    double sum = 0;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) sum += double(q[std::size_t(std::abs(dy) * (r + 1) + std::abs(dx))]);
    EXPECT_NEAR(sum, 1.0, 1e-5);
    EXPECT_GT(q[0], 1.5f);
    EXPECT_LT(q[1], 0.0f);
  }
  EXPECT_GT(thermalDeblurKernel(0.7, 8)[0], thermalDeblurKernel(0.7, 4)[0]);
  EXPECT_EQ(thermalDeblurKernel(0.0, 8), std::vector<float>{1.0f});  // no blur: the pixel alone
  EXPECT_EQ(thermalDeblurKernel(0.7, 0), std::vector<float>{1.0f});
  EXPECT_THROW(thermalDeblurKernel(-1.0, 8), GpuError);
  EXPECT_THROW(thermalDeblurKernel(std::nan(""), 8), GpuError);
  EXPECT_THROW(thermalDeblurKernel(0.7, -1), GpuError);
  EXPECT_THROW(deblurKernelRadius({1.0f, 2.0f}), GpuError);
  EXPECT_THROW(deblurKernelRadius(std::vector<float>(49, 0.0f)), GpuError);  // radius 6: too wide
}

}  // namespace
}  // namespace thermomap::gpu

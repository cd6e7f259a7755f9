#pragma once
// The synthetic input the point benchmarks share: a camera of the given size and a scan-like
// cloud in front of it (1-40 m, about a tenth outside the field of view), same seed every run.
#include <cstddef>
#include <glm/vec4.hpp>
#include <random>
#include <vector>

#include "core/camera_model.hpp"

namespace thermomap::bench {

inline CameraModel benchCamera(int width, int height) {
  const double f = 0.8 * width;
  return {width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0, -0.2, 0.05, 0.0005, -0.0005, 0.0};
}

inline std::vector<glm::vec4> benchPoints(std::size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> xy(-0.75f, 0.75f), z(1.0f, 40.0f);
  std::vector<glm::vec4> points(n);
  for (auto& p : points) {
    const float d = z(rng);
    p = {xy(rng) * d, xy(rng) * d * 0.8f, d, 1.0f};
  }
  return points;
}

}  // namespace thermomap::bench

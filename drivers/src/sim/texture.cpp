#include "sim/texture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace thermomap::drivers::sim {
namespace {

double hash01(std::int64_t x, std::int64_t y, unsigned salt) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                    (static_cast<std::uint64_t>(y) + 0x632BE59BD9B4E019ull + salt) * 0xC2B2AE3D27D4EB4Full;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Distance (in the grid's units) from the nearest joint line of a w x h tile grid.
double jointDistance(double x, double y, double w, double h) {
  const double fx = x / w - std::floor(x / w), fy = y / h - std::floor(y / h);
  return std::min({fx * w, (1 - fx) * w, fy * h, (1 - fy) * h});
}

}  // namespace

double valueNoise(double x, double y, unsigned salt) {
  // A 256x256 lattice of hashed values per salt, wrapped: four table reads instead of four
  // hashes per call (texturing is a large share of the RGB rendering time). The wrap period is
  // 256 lattice cells, i.e. 20 m or more at the frequencies used here.
  constexpr int kSize = 256, kSalts = 10;
  static const std::vector<float> lattice = [] {
    std::vector<float> t(static_cast<std::size_t>(kSize * kSize * kSalts));
    for (int s = 0; s < kSalts; ++s)
      for (int j = 0; j < kSize; ++j)
        for (int i = 0; i < kSize; ++i)
          t[static_cast<std::size_t>((s * kSize + j) * kSize + i)] = static_cast<float>(hash01(i, j, static_cast<unsigned>(s)));
    return t;
  }();
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  double a = x - fx, b = y - fy;
  a = a * a * (3 - 2 * a);
  b = b * b * (3 - 2 * b);
  const float* table = lattice.data() + static_cast<std::size_t>(salt % kSalts) * kSize * kSize;
  auto at = [&](std::int64_t i, std::int64_t j) {
    return static_cast<double>(table[static_cast<std::size_t>((j & (kSize - 1)) * kSize + (i & (kSize - 1)))]);
  };
  return (at(ix, iy) * (1 - a) + at(ix + 1, iy) * a) * (1 - b) + (at(ix, iy + 1) * (1 - a) + at(ix + 1, iy + 1) * a) * b;
}

Eigen::Vector3d textureAlbedo(const Material& m, const Eigen::Vector3d& p, int axis) {
  // 2D coordinates in the face plane; vertical faces use (horizontal, z).
  const double x = axis == 0 ? p.y() : p.x();
  const double y = axis == 2 ? p.y() : p.z();
  double shade = 1.0;
  switch (m.texture) {
    case Texture::Concrete: {
      shade = 0.85 + 0.2 * valueNoise(x * 2.0, y * 2.0, 1) + 0.12 * valueNoise(x * 12.0, y * 12.0, 2);
      if (jointDistance(x, y, 1.2, 0.6) < 0.012) shade *= 0.55;  // formwork panel joints
      break;
    }
    case Texture::Paving: {
      const double tile = 0.5;
      const double tone = hash01(static_cast<std::int64_t>(std::floor(x / tile)),
                                 static_cast<std::int64_t>(std::floor(y / tile)), 3);
      shade = 0.75 + 0.4 * tone + 0.08 * valueNoise(x * 20.0, y * 20.0, 4);
      if (jointDistance(x, y, tile, tile) < 0.01) shade = 0.35;
      break;
    }
    case Texture::Grass:
    case Texture::Foliage:
      shade = 0.6 + 0.5 * valueNoise(x * 6.0, y * 6.0, 5) + 0.3 * valueNoise(x * 25.0, y * 25.0, 6);
      break;
    case Texture::Bark:
      shade = 0.7 + 0.5 * valueNoise(x * 3.0, y * 30.0, 7);
      break;
    case Texture::Metal:
      shade = 0.95 + 0.1 * valueNoise(x * 4.0, y * 4.0, 8);
      break;
    case Texture::Asphalt:
      shade = 0.8 + 0.4 * valueNoise(x * 30.0, y * 30.0, 9);
      break;
    case Texture::Glass:
      shade = 1.0;
      break;
  }
  return (m.albedo * shade).cwiseMin(1.0);
}

}  // namespace thermomap::drivers::sim

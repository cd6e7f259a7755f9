#include "drivers/sim/lidar_pattern.hpp"

#include <cmath>

namespace thermomap::drivers::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d fromAngles(double azimuth, double elevation) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

std::vector<Beam> avia(const RigLidar& lidar, double t0) {
  const double period = 1.0 / lidar.rateHz;
  const double dt = 1.0 / lidar.pointsPerSecond;
  const long first = std::lround(std::ceil(t0 / dt - 1e-9)), last = std::lround(std::ceil((t0 + period) / dt - 1e-9));
  std::vector<Beam> beams;
  beams.reserve(static_cast<std::size_t>(last - first));
  // Prism rates chosen incommensurate, so the rosette never closes (non-repetitive coverage).
  const double w1 = 2 * M_PI * 131.7, w2 = -2 * M_PI * 83.3;
  const double halfH = 0.5 * 70.4 * kDeg, halfV = 0.5 * 77.2 * kDeg;
  for (long k = first; k < last; ++k) {
    const double t = static_cast<double>(k) * dt;
    const int beam = static_cast<int>(k % 6);
    // Two unit rotating vectors sum to a point in the unit disc; six beams sit side by side.
    const double ph = beam * 0.9;
    const double u = 0.5 * (std::cos(w1 * t + ph) + std::cos(w2 * t));
    const double v = 0.5 * (std::sin(w1 * t + ph) + std::sin(w2 * t));
    const double az = halfH * u, el = halfV * v;
    beams.push_back({t, Eigen::Vector3d(1.0, std::tan(az), std::tan(el)).normalized(), static_cast<std::uint16_t>(beam)});
  }
  return beams;
}

std::vector<Beam> spinning(const RigLidar& lidar, double t0) {
  const double period = 1.0 / lidar.rateHz;
  const int columns = std::max(1, static_cast<int>(std::lround(lidar.pointsPerSecond / 32.0 / lidar.rateHz)));
  std::vector<Beam> beams;
  beams.reserve(static_cast<std::size_t>(columns) * 32);
  for (int c = 0; c < columns; ++c) {
    const double t = t0 + period * c / columns;
    const double azimuth = -2 * M_PI * c / columns;  // clockwise seen from above, like most spinners
    for (int r = 0; r < 32; ++r) {
      const double elevation = (-22.5 + 45.0 * r / 31.0) * kDeg;
      beams.push_back({t, fromAngles(azimuth, elevation), static_cast<std::uint16_t>(r)});
    }
  }
  return beams;
}

}  // namespace

std::vector<Beam> lidarBeams(const RigLidar& lidar, double t0) {
  return lidar.model == LidarModel::Avia ? avia(lidar, t0) : spinning(lidar, t0);
}

std::array<long, 4> beamNeighbours(const RigLidar& lidar, std::size_t count, std::size_t i) {
  const long n = static_cast<long>(count), k = static_cast<long>(i);
  auto within = [n](long j) { return j >= 0 && j < n ? j : -1L; };
  if (lidar.model == LidarModel::Avia) return {within(k - 6), within(k + 6), -1, -1};
  const long ring = k % 32;  // spinning: column-major, 32 rings a column
  return {ring > 0 ? k - 1 : -1, ring < 31 ? within(k + 1) : -1, within(k - 32), within(k + 32)};
}

}  // namespace thermomap::drivers::sim

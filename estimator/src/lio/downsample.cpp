#include "estimator/lio/downsample.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace thermomap::estimator {

std::vector<int> voxelDownsample(const std::vector<Eigen::Vector3d>& points, double leaf) {
  // One pass with a hash map: a cell keeps the point nearest to its centre (as FAST-LIO2's map
  // downsampling does), so the kept point is a real measurement, never an average across edges.
  struct Cell {
    int index;
    double d2;
  };
  std::unordered_map<std::uint64_t, Cell> cells;
  cells.reserve(points.size() / 2 + 16);
  std::vector<std::uint64_t> order;  // first-seen order of the cells, for a deterministic output
  order.reserve(points.size() / 4 + 16);
  constexpr std::uint64_t mask = (1u << 21) - 1;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    const Eigen::Vector3d f = (p / leaf).array().floor();
    const auto c = [&](double v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v)) & mask; };
    const std::uint64_t key = c(f.x()) | (c(f.y()) << 21) | (c(f.z()) << 42);
    const double d2 = (p - (f + Eigen::Vector3d::Constant(0.5)) * leaf).squaredNorm();
    const auto [it, inserted] = cells.try_emplace(key, Cell{static_cast<int>(i), d2});
    if (inserted) order.push_back(key);
    else if (d2 < it->second.d2) it->second = Cell{static_cast<int>(i), d2};
  }
  std::vector<int> kept;
  kept.reserve(order.size());
  for (const std::uint64_t key : order) kept.push_back(cells.at(key).index);
  return kept;
}

}  // namespace thermomap::estimator

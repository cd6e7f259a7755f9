#include "host/isolated_voxels.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace thermomap::host {
namespace {

std::uint64_t keyOf(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto part = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF; };
  return part(x) | part(y) << 21 | part(z) << 42;
}

}  // namespace

std::size_t removeIsolatedVoxels(std::vector<MapPoint>& points, double voxelSize, const IsolatedVoxelFilter& filter) {
  if (filter.maxPoints == 0 || points.empty()) return 0;
  const auto cell = [&](const MapPoint& p, int axis) {
    return static_cast<std::int64_t>(std::floor(static_cast<double>(p.position[axis]) / voxelSize));
  };
  std::unordered_set<std::uint64_t> occupied;
  occupied.reserve(points.size() * 2);
  for (const MapPoint& p : points) occupied.insert(keyOf(cell(p, 0), cell(p, 1), cell(p, 2)));
  const auto isolated = [&](const MapPoint& p) {
    if (p.points > filter.maxPoints) return false;
    const std::int64_t x = cell(p, 0), y = cell(p, 1), z = cell(p, 2);
    int neighbours = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if ((dx | dy | dz) != 0 && occupied.count(keyOf(x + dx, y + dy, z + dz)) && ++neighbours >= filter.minNeighbours)
            return false;
    return true;
  };
  std::vector<MapPoint> kept;
  kept.reserve(points.size());
  for (const MapPoint& p : points)
    if (!isolated(p)) kept.push_back(p);
  const std::size_t removed = points.size() - kept.size();
  points.swap(kept);
  return removed;
}

}  // namespace thermomap::host

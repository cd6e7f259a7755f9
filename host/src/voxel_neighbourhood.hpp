#pragma once
// What the semantic layer's tests share (host/src/anomalies.cpp, host/src/cold_lines.cpp): cell
// hashing, the points by cell for neighbourhood queries, quantiles and luminance.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <glm/glm.hpp>
#include <unordered_map>
#include <vector>

#include "host/map_point.hpp"
#include "host/pipeline_config.hpp"

namespace thermomap::host {

struct CellHash {
  std::size_t operator()(const glm::ivec3& c) const {
    return std::size_t(c.x) * 73856093u ^ std::size_t(c.y) * 19349663u ^ std::size_t(c.z) * 83492791u;
  }
  std::size_t operator()(const glm::ivec4& c) const { return (*this)(glm::ivec3(c)) ^ std::size_t(c.w) * 2654435761u; }
};

// The q-quantile of v (reordered): the element at q (n - 1).
template <class T>
double quantile(std::vector<T>& v, double q) {
  const auto at = v.begin() + std::ptrdiff_t(q * double(v.size() - 1));
  std::nth_element(v.begin(), at, v.end());
  return double(*at);
}

// Enough thermal samples to count (AnomalyConfig::minObservations) and a temperature.
inline bool observed(const MapPoint& p, const AnomalyConfig& c) {
  return p.thermalSamples >= std::uint32_t(c.minObservations) && std::isfinite(p.temperature);
}

inline double luminance(const MapPoint& p) { return 0.299 * p.rgb.x + 0.587 * p.rgb.y + 0.114 * p.rgb.z; }

inline Eigen::Vector3d position(const MapPoint& p) { return {p.position.x, p.position.y, p.position.z}; }

// The cell of the grid of this size that holds p (a voxel's, for the map's voxel size).
inline glm::ivec3 cellOf(const glm::vec3& p, double size) { return glm::ivec3(glm::floor(glm::dvec3(p) / size)); }

// The points by cell of a fixed size: the candidates for a neighbourhood query.
class PointCells {
 public:
  PointCells(const std::vector<MapPoint>& points, double size) : size_(size) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[cellOf(points[i].position, size_)].push_back(i);
  }
  // f(i) for every point in the cells that the box around centre +- reach touches.
  template <class F>
  void near(const Eigen::Vector3d& centre, double reach, F f) const {
    const glm::vec3 c(centre.x(), centre.y(), centre.z());
    const glm::ivec3 lo = cellOf(c - glm::vec3(float(reach)), size_), hi = cellOf(c + glm::vec3(float(reach)), size_);
    for (int z = lo.z; z <= hi.z; ++z)
      for (int y = lo.y; y <= hi.y; ++y)
        for (int x = lo.x; x <= hi.x; ++x) {
          const auto it = cells_.find(glm::ivec3(x, y, z));
          if (it != cells_.end())
            for (std::size_t i : it->second) f(i);
        }
  }

 private:
  double size_;
  std::unordered_map<glm::ivec3, std::vector<std::size_t>, CellHash> cells_;
};

}  // namespace thermomap::host

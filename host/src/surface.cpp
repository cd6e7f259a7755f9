#include "host/surface.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/error.hpp"

namespace thermomap::host {
namespace {

std::uint64_t cellKey(const glm::ivec3& c) {
  const auto u = [](int v) { return std::uint64_t(std::uint32_t(v + (1 << 20)) & 0x1fffffu); };
  return u(c.x) | u(c.y) << 21 | u(c.z) << 42;
}

// A full 3x3 neighbourhood of a flat surface has its mean on the centroid (up to noise); one
// cut by the surface's end is off by about half a voxel.
constexpr float kRim = 0.4f;

}  // namespace

std::vector<LocalSurface> localSurfaces(const std::vector<MapPoint>& points, double voxelSize, int radius,
                                        const std::vector<char>* only) {
  if (!(voxelSize > 0) || radius < 1) throw InputError("local surfaces: voxel size and radius must be positive");
  std::vector<glm::ivec3> cells(points.size());
  std::unordered_map<std::uint64_t, std::size_t> index;
  index.reserve(points.size() * 2);
  for (std::size_t i = 0; i < points.size(); ++i) {
    cells[i] = glm::ivec3(glm::floor(glm::dvec3(points[i].position) / voxelSize));
    index.emplace(cellKey(cells[i]), i);
  }
  if (only && only->size() != points.size()) throw InputError("local surfaces: the subset does not match the points");
  std::vector<LocalSurface> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (only && !(*only)[i]) continue;
    // Moments about the voxel's own centroid (small numbers: no cancellation in float maps).
    const Eigen::Vector3d origin(points[i].position.x, points[i].position.y, points[i].position.z);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
    double weight = 0;
    int voxels = 0;
    for (int dz = -radius; dz <= radius; ++dz)
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const auto it = index.find(cellKey(cells[i] + glm::ivec3(dx, dy, dz)));
          if (it == index.end()) continue;
          const MapPoint& q = points[it->second];
          const double w = std::max<std::uint32_t>(q.points, 1);
          const Eigen::Vector3d d = Eigen::Vector3d(q.position.x, q.position.y, q.position.z) - origin;
          sum += w * d;
          sum2 += w * d * d.transpose();
          weight += w;
          ++voxels;
        }
    if (voxels < 4) continue;  // a plane needs more than a line of voxels
    const Eigen::Vector3d mean = sum / weight;
    const Eigen::Matrix3d cov = sum2 / weight - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
    const double total = lambda.sum();
    if (!(total > 0)) continue;
    const Eigen::Vector3d n = eig.eigenvectors().col(0);
    LocalSurface& s = out[i];
    s.normal = glm::vec3(float(n.x()), float(n.y()), float(n.z()));
    s.offset = float(-n.dot(mean));  // the centroid is the origin: its distance from the plane through `mean`
    s.curvature = float(lambda[0] / total);
    s.support = std::uint32_t(weight);
    s.rim = float((mean - n.dot(mean) * n).norm() / voxelSize);
  }
  // An edge voxel's own plane can look flat (one face dominates its neighbourhood) while the
  // neighbours across the edge disagree: the coherence catches it.
  for (std::size_t i = 0; i < points.size(); ++i) {
    LocalSurface& s = out[i];
    if (s.support == 0) continue;
    float coherence = 1;
    bool nearRim = false;
    for (int dz = -radius; dz <= radius; ++dz)
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const auto it = index.find(cellKey(cells[i] + glm::ivec3(dx, dy, dz)));
          if (it == index.end() || out[it->second].support == 0) continue;
          coherence = std::min(coherence, std::abs(glm::dot(s.normal, out[it->second].normal)));
          nearRim = nearRim || out[it->second].rim > kRim;
        }
    s.coherence = coherence;
    s.nearRim = nearRim;
  }
  return out;
}

std::size_t refineCentroids(std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces, double voxelSize,
                            const CentroidRefinement& settings) {
  if (surfaces.size() != points.size())
    throw InputError("centroid refinement: " + std::to_string(surfaces.size()) + " surfaces for " +
                     std::to_string(points.size()) + " points");
  const auto enough = [&](const LocalSurface& s, std::size_t i) {
    return s.support >= std::uint32_t(settings.minSupportFactor) * std::max<std::uint32_t>(points[i].points, 1);
  };
  // Decide on the original centroids first: moving some must not change their neighbours' fits.
  std::vector<glm::vec3> shift(points.size(), glm::vec3(0.0f));
  std::vector<char> thin(points.size(), 0);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LocalSurface& s = surfaces[i];
    if (!enough(s, i)) {
      thin[i] = 1;
      continue;
    }
    if (!s.planar(settings.maxCurvature, settings.minCoherence)) continue;
    shift[i] = s.offset * s.normal;
    ++moved;
  }
  if (settings.wideRadius > 1) {
    const std::vector<LocalSurface> wide = localSurfaces(points, voxelSize, settings.wideRadius, &thin);
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!thin[i] || !enough(wide[i], i) || !wide[i].planar(settings.maxCurvature, settings.minCoherence)) continue;
      shift[i] = wide[i].offset * wide[i].normal;
      ++moved;
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) points[i].position -= shift[i];
  return moved;
}

}  // namespace thermomap::host

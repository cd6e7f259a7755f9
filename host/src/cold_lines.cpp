#include "cold_lines.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "voxel_neighbourhood.hpp"

namespace thermomap::host {
namespace {

// The profile across a line: the sides are the surface 0.07-0.16 m away on either side (past
// the band a crack cools, within the width a shadow darkens), in a strip 0.12 m wide, tried in
// eight directions 22.5 degrees apart. In the plane: within 3 cm of it along its normal.
constexpr double kSideNear = 0.07, kSideFar = 0.16, kStripHalf = 0.06, kInPlane = 0.03;
constexpr int kDirections = 8;
constexpr double kAlongShare = 0.9;  // along the line, at most this share of the depth warmer
constexpr int kMinSide = 3;  // observed voxels per side
// The surface around: observed voxels of the plane between 0.15 m and this far.
constexpr double kAroundInner = 0.15, kAroundOuter = 0.5;
constexpr std::size_t kMinAround = 20;
constexpr float kMaxCurvature = 0.1f;
// Off the plane by more than kStandOff (past the range noise of a voxel's centroid), within
// kClear of the voxel along it: a structure.
constexpr double kStandOff = 0.08, kClear = 0.25;
constexpr int kMaxStandingOff = 3;

struct Side {
  double t = 0, l = 0;
  int n = 0, coloured = 0;
  void add(const MapPoint& p) {
    t += double(p.temperature);
    ++n;
    if (p.coloured()) {
      l += luminance(p);
      ++coloured;
    }
  }
};

}  // namespace

std::vector<char> coldLineVoxels(const std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces,
                                 double voxelSize, const AnomalyConfig& c, const std::vector<double>& surrounding,
                                 const std::vector<char>& taken) {
  std::vector<char> out(points.size(), 0);
  if (!(c.lineMinLengthM > 0)) return out;
  std::unordered_map<glm::ivec3, std::size_t, CellHash> index;
  std::vector<glm::ivec3> cells(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    cells[i] = cellOf(points[i].position, voxelSize);
    index.emplace(cells[i], i);
  }
  const PointCells around(points, kAroundOuter);
  const int reach = std::max(1, int(std::lround(kSideFar / voxelSize)));  // a centroid this many cells off may still be inside
  std::array<double, kDirections> cosine{}, sine{};
  for (int k = 0; k < kDirections; ++k) {
    cosine[std::size_t(k)] = std::cos(M_PI * k / kDirections);
    sine[std::size_t(k)] = std::sin(M_PI * k / kDirections);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    // Flat, but not as flat as the cold-region rule asks, and rims are fine: a wall whose plane
    // runs along a voxel boundary is split between two layers of voxels (curvature up to about
    // 0.07, and "rims" inside it); the profile needs the surface on both sides anyway.
    if (taken[i] || !p.coloured() || !observed(p, c) || !surfaces[i].planar(kMaxCurvature, c.coldMinCoherence)) continue;
    if (!(double(p.temperature) <= surrounding[i] - c.lineBelowK)) continue;  // also for NaN
    const Eigen::Vector3d n = Eigen::Vector3d(surfaces[i].normal.x, surfaces[i].normal.y, surfaces[i].normal.z);
    if (n.squaredNorm() == 0) continue;
    // The profile in each direction u (e1 rotated in the plane); v is across the strip.
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    std::array<std::array<Side, 2>, kDirections> sides{};
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const auto it = index.find(cells[i] + glm::ivec3(dx, dy, dz));
          if (it == index.end() || !observed(points[it->second], c)) continue;
          const Eigen::Vector3d d = position(points[it->second]) - position(p);
          if (std::abs(d.dot(n)) > kInPlane) continue;
          const double a1 = d.dot(e1), a2 = d.dot(e2);
          for (std::size_t k = 0; k < sides.size(); ++k) {
            const double u = cosine[k] * a1 + sine[k] * a2, v = -sine[k] * a1 + cosine[k] * a2;
            if (std::abs(v) < kStripHalf && std::abs(u) > kSideNear && std::abs(u) < kSideFar)
              sides[k][u > 0 ? 0 : 1].add(points[it->second]);
          }
        }
    // The direction across the line is the one of the deepest valley. Along the line (at right
    // angles) the surface must stay nearer the voxel's temperature than the sides' (the corner
    // of a cold patch is a valley diagonally, but warm along one side).
    double depth = -1e300, darkness = 1e300;
    std::size_t across = 0;
    for (std::size_t k = 0; k < sides.size(); ++k) {
      const std::array<Side, 2>& s = sides[k];
      if (s[0].n < kMinSide || s[1].n < kMinSide || s[0].coloured < kMinSide || s[1].coloured < kMinSide) continue;
      const double d = std::min(s[0].t / s[0].n, s[1].t / s[1].n) - double(p.temperature);
      if (d <= depth) continue;
      depth = d;
      darkness = luminance(p) / std::max(1e-9, std::min(s[0].l / s[0].coloured, s[1].l / s[1].coloured));
      across = k;
    }
    if (depth < c.lineDeltaK || darkness > c.lineMaxLuminanceRatio) continue;
    const std::array<Side, 2>& along = sides[(across + kDirections / 2) % kDirections];
    if (std::any_of(along.begin(), along.end(), [&](const Side& s) {
          return s.n > 0 && s.t / s.n - double(p.temperature) > kAlongShare * depth;
        }))
      continue;
    // And below the surface around it, not just a dip between two warmer bands; and clear of
    // anything standing off the surface nearby (a pipe or a frame casts thin shadows beside it,
    // and its thermal pixels mix with the surface's).
    std::vector<float> t;
    int standingOff = 0;
    around.near(position(p), kAroundOuter, [&](std::size_t j) {
      const Eigen::Vector3d d = position(points[j]) - position(p);
      const double r2 = d.squaredNorm(), off = std::abs(d.dot(n));
      if (off > kInPlane) {
        standingOff += off > kStandOff && off < kAroundOuter && r2 - off * off < kClear * kClear;
        return;
      }
      if (r2 < kAroundInner * kAroundInner || r2 > kAroundOuter * kAroundOuter) return;
      if (observed(points[j], c)) t.push_back(points[j].temperature);
    });
    out[i] = standingOff < kMaxStandingOff && t.size() >= kMinAround && quantile(t, 0.25) - double(p.temperature) >= c.lineBelowK;
  }
  return out;
}

bool isLine(const std::vector<MapPoint>& points, const std::vector<std::size_t>& members, const AnomalyConfig& c) {
  if (members.size() < 2) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i : members) mean += position(points[i]);
  mean /= double(members.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i : members) {
    const Eigen::Vector3d d = position(points[i]) - mean;
    cov += d * d.transpose();
  }
  cov /= double(members.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // A uniform segment of length L has variance L^2 / 12 along it.
  return std::sqrt(12 * std::max(0.0, eig.eigenvalues()[2])) >= c.lineMinLengthM;
}

}  // namespace thermomap::host

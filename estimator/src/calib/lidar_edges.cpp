// LiDAR edges where planes meet: per voxel, RANSAC planes (checked to be 2D patches, not one
// scan line), then every pair of planes in a voxel at a clear angle gives an intersection line,
// sampled where both planes have points close to it (depth-continuous edges: no foreground
// bleeding). Optionally, depth-discontinuity edges along the rings of a spinning LiDAR.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "estimator/calib/lidar_camera.hpp"

namespace thermomap::estimator {

namespace {

struct Plane {
  Eigen::Vector3d normal, centroid;
  double offset = 0;  // normal . x + offset = 0
  std::vector<Eigen::Vector3d> points;
};

struct KeyHash {
  std::size_t operator()(const Eigen::Vector3i& k) const {
    return std::size_t(k.x()) * 73856093u ^ std::size_t(k.y()) * 19349663u ^ std::size_t(k.z()) * 83492791u;
  }
};

// PCA plane of points; false when they do not span a 2D patch.
bool fitPlane(const std::vector<Eigen::Vector3d>& pts, const LidarEdgeOptions& o, Plane& plane) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  cov /= double(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (std::sqrt(std::max(ev(0), 0.0)) > 0.5 * o.planeThreshold) return false;  // not flat
  if (std::sqrt(std::max(ev(1), 0.0)) < 0.08 * o.voxelSize) return false;     // a line, not a patch
  plane.normal = es.eigenvectors().col(0).normalized();
  plane.centroid = mean;
  plane.offset = -plane.normal.dot(mean);
  return true;
}

std::vector<Plane> voxelPlanes(std::vector<Eigen::Vector3d> pts, const LidarEdgeOptions& o, std::mt19937& rng) {
  std::vector<Plane> planes;
  for (int k = 0; k < o.maxPlanesPerVoxel && int(pts.size()) >= o.minPlanePoints; ++k) {
    std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
    Eigen::Vector3d bestN = Eigen::Vector3d::Zero();
    double bestD = 0;
    int bestCount = 0;
    for (int it = 0; it < 60; ++it) {
      const Eigen::Vector3d& a = pts[pick(rng)];
      const Eigen::Vector3d& b = pts[pick(rng)];
      const Eigen::Vector3d& c = pts[pick(rng)];
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-9) continue;
      n.normalize();
      const double d = -n.dot(a);
      int count = 0;
      for (const auto& p : pts) count += std::abs(n.dot(p) + d) < o.planeThreshold;
      if (count > bestCount) {
        bestCount = count;
        bestN = n;
        bestD = d;
      }
    }
    if (bestCount < o.minPlanePoints) break;
    std::vector<Eigen::Vector3d> in, out;
    for (const auto& p : pts) (std::abs(bestN.dot(p) + bestD) < o.planeThreshold ? in : out).push_back(p);
    Plane plane;
    if (fitPlane(in, o, plane)) {
      // Refit inliers against the least-squares plane.
      std::vector<Eigen::Vector3d> in2, out2 = out;
      for (const auto& p : in) (std::abs(plane.normal.dot(p) + plane.offset) < o.planeThreshold ? in2 : out2).push_back(p);
      if (int(in2.size()) >= o.minPlanePoints && fitPlane(in2, o, plane)) {
        plane.points = std::move(in2);
        planes.push_back(std::move(plane));
        pts = std::move(out2);
        continue;
      }
    }
    pts = std::move(out);  // this support set is no usable patch; look for others
  }
  return planes;
}

// Marks bins of `step` along t that lie within gap/2 of a support value.
std::vector<char> coverage(const std::vector<double>& ts, double t0, int bins, double step, double gap) {
  std::vector<char> cov(std::size_t(bins), 0);
  for (double t : ts) {
    const int lo = std::max(0, int(std::floor((t - gap / 2 - t0) / step)));
    const int hi = std::min(bins - 1, int(std::ceil((t + gap / 2 - t0) / step)));
    for (int b = lo; b <= hi; ++b) cov[std::size_t(b)] = 1;
  }
  return cov;
}

void intersect(const Plane& a, const Plane& b, const LidarEdgeOptions& o, std::vector<EdgePoint>& out) {
  const double c = std::abs(a.normal.dot(b.normal));
  const double cosMin = std::cos(o.minAngleDeg * M_PI / 180), cosMax = std::abs(std::cos(o.maxAngleDeg * M_PI / 180));
  if (c > std::max(cosMin, cosMax)) return;
  const Eigen::Vector3d d = a.normal.cross(b.normal).normalized();
  Eigen::Matrix3d A;
  A.row(0) = a.normal.transpose();
  A.row(1) = b.normal.transpose();
  A.row(2) = d.transpose();
  const Eigen::Vector3d x0 = A.inverse() * Eigen::Vector3d(-a.offset, -b.offset, d.dot(0.5 * (a.centroid + b.centroid)));
  std::vector<double> ta, tb;
  for (const auto& [plane, ts] : {std::pair{&a, &ta}, std::pair{&b, &tb}})
    for (const auto& p : plane->points) {
      const Eigen::Vector3d v = p - x0;
      const double t = d.dot(v);
      if ((v - t * d).norm() < o.supportRadius) ts->push_back(t);
    }
  if (ta.empty() || tb.empty()) return;
  const double t0 = std::max(*std::min_element(ta.begin(), ta.end()), *std::min_element(tb.begin(), tb.end())) - o.supportGap;
  const double t1 = std::min(*std::max_element(ta.begin(), ta.end()), *std::max_element(tb.begin(), tb.end())) + o.supportGap;
  if (t1 <= t0) return;
  const int bins = int(std::ceil((t1 - t0) / o.edgeStep)) + 1;
  const auto ca = coverage(ta, t0, bins, o.edgeStep, o.supportGap), cb = coverage(tb, t0, bins, o.edgeStep, o.supportGap);
  for (int i = 0; i < bins; ++i)
    if (ca[std::size_t(i)] && cb[std::size_t(i)]) out.push_back({x0 + (t0 + i * o.edgeStep) * d, d});
}

// Depth-discontinuity edges of a spinning LiDAR: points are grouped into rings by elevation (each
// beam has a fixed elevation), sorted by azimuth, and where neighbouring returns jump in range the
// nearer one marks the foreground outline (conservative: the true edge lies between the two).
// Jumps that line up across neighbouring rings form an outline; its direction comes from the
// line through them. Non-repetitive scanners have no rings: nothing is added.
void depthEdges(const std::vector<Eigen::Vector3d>& pts, const LidarEdgeOptions& o, std::vector<EdgePoint>& out) {
  struct Polar {
    double el, az, r;
    int i;
  };
  std::vector<Polar> polar;
  polar.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d& p = pts[i];
    polar.push_back({std::atan2(p.z(), std::hypot(p.x(), p.y())), std::atan2(p.y(), p.x()), p.norm(), int(i)});
  }
  std::sort(polar.begin(), polar.end(), [](const Polar& a, const Polar& b) { return a.el < b.el; });
  const double ringGap = 0.04 * M_PI / 180, azGap = o.maxNeighbourAzimuthDeg * M_PI / 180;
  std::vector<std::pair<std::size_t, std::size_t>> rings;
  for (std::size_t a = 0; a < polar.size();) {
    std::size_t b = a + 1;
    while (b < polar.size() && polar[b].el - polar[b - 1].el < ringGap) ++b;
    rings.emplace_back(a, b);
    a = b;
  }
  if (rings.size() < 4 || rings.size() > 512) return;
  struct Jump {
    Eigen::Vector3d p;
    int ring;
  };
  std::vector<Jump> jumps;
  for (std::size_t ring = 0; ring < rings.size(); ++ring) {
    const auto [a, b] = rings[ring];
    if (b - a < 100) continue;  // not a ring
    std::sort(polar.begin() + std::ptrdiff_t(a), polar.begin() + std::ptrdiff_t(b),
              [](const Polar& x, const Polar& y) { return x.az < y.az; });
    for (std::size_t k = a; k + 1 < b; ++k) {
      const Polar &p = polar[k], &q = polar[k + 1];
      if (q.az - p.az > azGap) continue;
      const double near = std::min(p.r, q.r), jump = std::abs(p.r - q.r);
      if (jump < std::max(o.minDepthJump, 0.1 * near) || near > o.maxDepthEdgeRange) continue;
      jumps.push_back({pts[std::size_t(p.r < q.r ? p.i : q.i)], int(ring)});
    }
  }
  // Keep jumps that line up with jumps on other rings nearby (an object's outline, not foliage
  // noise); the line through them gives the edge direction.
  const double link = o.depthLinkRadius;
  std::unordered_map<Eigen::Vector3i, std::vector<int>, KeyHash> cells;
  for (std::size_t i = 0; i < jumps.size(); ++i)
    cells[(jumps[i].p / link).array().floor().cast<int>().matrix()].push_back(int(i));
  for (const Jump& j : jumps) {
    const Eigen::Vector3i c = (j.p / link).array().floor().cast<int>().matrix();
    std::vector<Eigen::Vector3d> near{j.p};
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(c + Eigen::Vector3i(dx, dy, dz));
          if (it == cells.end()) continue;
          for (int n : it->second)
            if (jumps[std::size_t(n)].ring != j.ring && (jumps[std::size_t(n)].p - j.p).norm() < link)
              near.push_back(jumps[std::size_t(n)].p);
        }
    if (near.size() < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : near) mean += p;
    mean /= double(near.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : near) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    if (es.eigenvalues()(1) > 0.05 * es.eigenvalues()(2)) continue;  // not a line
    out.push_back({j.p, es.eigenvectors().col(2).normalized()});
  }
}

}  // namespace

std::vector<EdgePoint> extractLidarEdges(const std::vector<Eigen::Vector3f>& cloud, const LidarEdgeOptions& o) {
  std::unordered_map<Eigen::Vector3i, std::vector<Eigen::Vector3d>, KeyHash> voxels;
  std::vector<Eigen::Vector3d> valid;
  for (const auto& pf : cloud) {
    if (!pf.allFinite()) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    if (p.squaredNorm() < 1e-6) continue;  // "no return" placeholders
    voxels[(p / o.voxelSize).array().floor().cast<int>().matrix()].push_back(p);
    if (o.depthDiscontinuities) valid.push_back(p);
  }
  std::vector<Eigen::Vector3i> keys;
  for (const auto& [k, pts] : voxels)
    if (int(pts.size()) >= o.minVoxelPoints) keys.push_back(k);
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  std::vector<EdgePoint> edges;
  std::mt19937 rng(7);  // deterministic per cloud
  for (const auto& k : keys) {
    const std::vector<Plane> planes = voxelPlanes(voxels[k], o, rng);
    for (std::size_t i = 0; i < planes.size(); ++i)
      for (std::size_t j = i + 1; j < planes.size(); ++j) intersect(planes[i], planes[j], o, edges);
  }
  if (o.depthDiscontinuities) depthEdges(valid, o, edges);
  return edges;
}

}  // namespace thermomap::estimator

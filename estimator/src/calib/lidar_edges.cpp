// LiDAR edges where planes meet: per voxel, RANSAC planes (checked to be 2D patches, not one
// scan line), then every pair of planes in a voxel at a clear angle gives an intersection line,
// sampled where both planes have points close to it (depth-continuous edges: no foreground
// bleeding), in runs of at least minEdgeLength. Optionally, depth-discontinuity edges from a
// range image, along the rings themselves for a single spinning scan.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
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

// Directions from the LiDAR origin, radians: azimuth about z, elevation above the xy plane.
double azimuth(const Eigen::Vector3d& p) { return std::atan2(p.y(), p.x()); }
double elevation(const Eigen::Vector3d& p) { return std::atan2(p.z(), std::hypot(p.x(), p.y())); }

// A spherical range image around the LiDAR origin (one cell per depthCellDeg, the nearest return
// per cell, up to maxDepthEdgeRange), which both range-image edge kinds read.
struct RangeImage {
  struct Cell {
    double r = 0;
    int i = -1;  // point index
  };
  double cell = 0;
  int W = 0, H = 0;
  std::unordered_map<long long, Cell> cells;

  RangeImage(const std::vector<Eigen::Vector3d>& pts, const LidarEdgeOptions& o)
      : cell(o.depthCellDeg * M_PI / 180), W(int(std::ceil(2 * M_PI / cell))), H(int(std::ceil(M_PI / cell))) {
    cells.reserve(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3d& p = pts[i];
      const double r = p.norm();
      if (r > o.maxDepthEdgeRange) continue;
      const int col = std::clamp(int((azimuth(p) + M_PI) / cell), 0, W - 1);
      const int row = std::clamp(int((elevation(p) + M_PI / 2) / cell), 0, H - 1);
      Cell& c = cells[static_cast<long long>(row) * W + col];
      if (c.i < 0 || r < c.r) c = {r, int(i)};
    }
  }

  // The next filled cell from (row, col) along an axis (0 azimuth, wrapping; 1 elevation) and
  // direction, within maxGap cells.
  const Cell* next(int row, int col, int axis, int dir, int maxGap) const {
    for (int k = 1; k <= maxGap; ++k) {
      const int r2 = row + (axis ? dir * k : 0), c2 = ((col + (axis ? 0 : dir * k)) % W + W) % W;
      if (r2 < 0 || r2 >= H) return nullptr;
      const auto it = cells.find(static_cast<long long>(r2) * W + c2);
      if (it != cells.end()) return &it->second;
    }
    return nullptr;
  }
};

// Edge samples on a 10 cm grid, for the line check both range-image edge kinds make: the
// samples within a range-dependent radius of a sample, and the line through them.
class SampleGrid {
 public:
  explicit SampleGrid(std::vector<Eigen::Vector3d> samples) : samples_(std::move(samples)) {
    for (int j = 0; j < int(samples_.size()); ++j) cells_[cellOf(samples_[std::size_t(j)])].push_back(j);
  }
  // Direction of the line through the samples within radius of p: nullopt with fewer than
  // minNeighbours of them; zero for a blob (the spread across it above 5 % of that along it).
  std::optional<Eigen::Vector3d> lineAt(const Eigen::Vector3d& p, double radius, int minNeighbours) const {
    const int reach = int(std::ceil(radius / kBin));
    const Eigen::Vector3i c = cellOf(p);
    std::vector<Eigen::Vector3d> near;
    for (int dx = -reach; dx <= reach; ++dx)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dz = -reach; dz <= reach; ++dz) {
          const auto it = cells_.find(c + Eigen::Vector3i(dx, dy, dz));
          if (it == cells_.end()) continue;
          for (int n : it->second)
            if ((samples_[std::size_t(n)] - p).norm() < radius) near.push_back(samples_[std::size_t(n)]);
        }
    if (int(near.size()) < minNeighbours) return std::nullopt;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& q : near) mean += q;
    mean /= double(near.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& q : near) cov += (q - mean) * (q - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    if (es.eigenvalues()(1) > 0.05 * es.eigenvalues()(2)) return Eigen::Vector3d::Zero();
    return es.eigenvectors().col(2).normalized();
  }

 private:
  static constexpr double kBin = 0.1;
  static Eigen::Vector3i cellOf(const Eigen::Vector3d& p) { return (p / kBin).array().floor().cast<int>().matrix(); }
  std::vector<Eigen::Vector3d> samples_;
  std::unordered_map<Eigen::Vector3i, std::vector<int>, KeyHash> cells_;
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
  // Short runs are chance intersections (foliage, clutter): keep runs of minEdgeLength or more.
  const int minRun = std::max(1, int(std::ceil(o.minEdgeLength / o.edgeStep)));
  for (int i = 0; i < bins;) {
    if (!(ca[std::size_t(i)] && cb[std::size_t(i)])) {
      ++i;
      continue;
    }
    int j = i;
    while (j < bins && ca[std::size_t(j)] && cb[std::size_t(j)]) ++j;
    if (j - i >= minRun)
      for (int k = i; k < j; ++k) out.push_back({x0 + (t0 + k * o.edgeStep) * d, d});
    i = j;
  }
}

// Rings of a single spinning scan: each laser has a fixed elevation, so the points' elevations
// fall into narrow, well separated clusters. Returns one ring index per point (-1: not in a
// ring), or nothing when the cloud shows no such structure (accumulated or non-repetitive scans).
std::optional<std::vector<int>> ringsByElevation(const std::vector<Eigen::Vector3d>& pts) {
  constexpr double kBinDeg = 0.02;
  constexpr int kMinGapBins = 2;  // an empty 0.04 deg between rings
  std::unordered_map<int, int> counts;
  std::vector<int> bin(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d& p = pts[i];
    bin[i] = int(std::floor(elevation(p) * 180 / M_PI / kBinDeg));
    ++counts[bin[i]];
  }
  std::vector<int> bins;
  for (const auto& [b, n] : counts)
    if (n >= 20) bins.push_back(b);  // a few stray points between rings leave the gaps empty
  std::sort(bins.begin(), bins.end());
  std::unordered_map<int, int> ringOf;
  int rings = 0;
  for (std::size_t k = 0; k < bins.size(); ++k) {
    if (k > 0 && bins[k] - bins[k - 1] > kMinGapBins) ++rings;
    ringOf[bins[k]] = rings;
  }
  ++rings;
  std::vector<int> ring(pts.size(), -1);
  std::size_t inRing = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto it = ringOf.find(bin[i]);
    if (it == ringOf.end()) continue;
    ring[i] = it->second;
    ++inRing;
  }
  // A ring spans a few bins at most; a continuum of elevations merges into few wide "rings".
  const bool rich = rings >= 8 && rings <= 256 && double(inRing) > 0.95 * double(pts.size()) &&
                    double(bins.size()) < 6.0 * rings;
  if (!rich) return std::nullopt;
  return ring;
}

// Depth-discontinuity edges along the rings of a single spinning scan: between azimuth
// neighbours of one ring, a jump to a much further range marks an outline; the sample is on the
// near (foreground) surface, at the range of the near point but half-way to the far neighbour's
// azimuth, where the outline lies on average (the near point itself sits inside the object by
// up to one azimuth step, a bias of several pixels at 0.2 deg steps).
std::array<std::vector<Eigen::Vector3d>, 2> ringJumps(const std::vector<Eigen::Vector3d>& pts,
                                                      const std::vector<int>& ring, const LidarEdgeOptions& o) {
  std::unordered_map<int, std::vector<std::pair<double, int>>> byRing;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (ring[i] >= 0)  // far returns too: the background behind an outline is often beyond maxDepthEdgeRange
      byRing[ring[i]].emplace_back(azimuth(pts[i]), int(i));
  const double maxStep = o.depthMaxGapCells * o.depthCellDeg * M_PI / 180;
  std::array<std::vector<Eigen::Vector3d>, 2> out;  // by the side the background lies on
  for (auto& [r, v] : byRing) {
    std::sort(v.begin(), v.end());
    const int n = int(v.size());
    if (n < 3) continue;
    auto at = [&](int k) { return v[std::size_t(((k % n) + n) % n)]; };
    for (int k = 0; k < n; ++k) {
      const auto [az, i] = at(k);
      const double ri = pts[std::size_t(i)].norm();
      if (ri > o.maxDepthEdgeRange) continue;
      for (int dir : {-1, 1}) {
        const auto [azn, j] = at(k + dir);
        const auto [azb, b] = at(k - dir);
        double step = std::abs(azn - az), back = std::abs(az - azb);
        if (step > M_PI) step = 2 * M_PI - step;
        if (back > M_PI) back = 2 * M_PI - back;
        if (step > maxStep || back > maxStep) continue;
        const double rn = pts[std::size_t(j)].norm(), rb = pts[std::size_t(b)].norm();
        const double jump = rn - ri;
        if (jump < std::max(o.minDepthJump, o.minRelativeDepthJump * ri)) continue;
        if (std::abs(rb - ri) > 0.3 * jump) continue;  // the near surface continues on the other side
        // Rotate the near point about the LiDAR's z axis by half the step towards the far one.
        const double half = 0.5 * dir * step;
        out[dir > 0].push_back(Eigen::AngleAxisd(half, Eigen::Vector3d::UnitZ()) * pts[std::size_t(i)]);
      }
    }
  }
  return out;
}

// Depth-discontinuity edges from a range image around the LiDAR origin (spherical cells, the
// nearest return per cell): where the next filled cell along azimuth or elevation lies much
// further, the nearer point marks an object's outline. Works for single spinning scans (rings
// leave empty rows: the next filled cell may be a few cells away) and for dense accumulated
// clouds of any scan pattern. Edge points whose neighbouring edge points form a line keep its
// direction; scattered jumps (foliage) are dropped.
void depthEdges(const std::vector<Eigen::Vector3d>& pts, const LidarEdgeOptions& o, std::vector<EdgePoint>& out) {
  const RangeImage image(pts, o);
  const double cell = image.cell;
  // A single spinning scan: along azimuth per ring, across rings in the range image, both at
  // sub-step positions; otherwise both axes in the range image at the near return.
  const std::optional<std::vector<int>> rings = o.ringEdges ? ringsByElevation(pts) : std::nullopt;
  std::vector<int> jumps;  // point indices
  std::vector<char> marked(pts.size(), 0);
  // Across the rings of a single scan, by the side the background lies on: half-way in elevation
  // to the far neighbour's ring (rings lie up to a degree apart), as along them.
  std::array<std::vector<Eigen::Vector3d>, 2> acrossRings;
  for (const auto& [key, c] : image.cells) {
    const int row = int(key / image.W), col = int(key % image.W);
    for (int axis = rings ? 1 : 0; axis < 2; ++axis)
      for (int dir : {-1, 1}) {
        // c is the foreground side: the neighbour beyond is much further, and the surface
        // continues smoothly on c's other side (a surface seen at a grazing angle, like the
        // ground between sparse rings, changes range steadily and is no outline).
        const RangeImage::Cell* n = image.next(row, col, axis, dir, o.depthMaxGapCells);
        if (!n || n->r - c.r < std::max(o.minDepthJump, o.minRelativeDepthJump * c.r)) continue;
        const RangeImage::Cell* b = image.next(row, col, axis, -dir, o.depthMaxGapCells);
        if (!b || std::abs(b->r - c.r) > 0.3 * (n->r - c.r)) continue;
        if (rings) {
          const Eigen::Vector3d& p = pts[std::size_t(c.i)];
          const Eigen::Vector3d& q = pts[std::size_t(n->i)];
          const double az = azimuth(p), el = 0.5 * (elevation(p) + elevation(q));
          acrossRings[dir > 0].push_back(
              c.r * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)));
          continue;
        }
        if (!marked[std::size_t(c.i)]) jumps.push_back(c.i);
        marked[std::size_t(c.i)] = 1;
      }
  }
  // Line check among the jumps: neighbours within a radius that grows with the range.
  const double link = o.depthLinkCells * cell;
  std::vector<Eigen::Vector3d> jumpPoints;
  for (int j : jumps) jumpPoints.push_back(pts[std::size_t(j)]);
  // Each side of an outline checked on its own: the two sides of a thin trunk or pole lie
  // within one link radius and together look like a blob.
  std::vector<std::vector<Eigen::Vector3d>> sets{std::move(jumpPoints)};
  if (rings) {
    for (std::vector<Eigen::Vector3d>& side : ringJumps(pts, *rings, o)) sets.push_back(std::move(side));
    for (std::vector<Eigen::Vector3d>& side : acrossRings) sets.push_back(std::move(side));
  }
  for (const std::vector<Eigen::Vector3d>& set : sets) {
    const SampleGrid lines(set);
    for (const Eigen::Vector3d& p : set) {
      const std::optional<Eigen::Vector3d> dir = lines.lineAt(p, std::max(0.05, link * p.norm()), o.depthMinNeighbours);
      if (dir && !dir->isZero()) out.push_back({p, *dir});  // not a line: no edge
    }
  }
}

// Reflectivity edges: in the same spherical range image as depthEdges, two neighbouring cells
// (the next filled one along azimuth or elevation) on one surface whose intensities differ
// clearly; the sample is their midpoint. Samples with enough neighbours on a line take its
// direction, the others stay undirected (a spinning scan crosses a lane line once per ring).
void intensityEdges(const std::vector<Eigen::Vector3d>& pts, const std::vector<float>& intensity,
                    const LidarEdgeOptions& o, std::vector<EdgePoint>& out) {
  const RangeImage image(pts, o);
  const double cell = image.cell;
  std::vector<Eigen::Vector3d> samples;
  for (const auto& [key, c] : image.cells) {
    const int row = int(key / image.W), col = int(key % image.W);
    for (int axis = 0; axis < 2; ++axis) {
      const RangeImage::Cell* n = image.next(row, col, axis, 1, o.depthMaxGapCells);  // only the next filled cell
      if (!n) continue;
      const double a = double(intensity[std::size_t(c.i)]), b = double(intensity[std::size_t(n->i)]);
      const double hi = std::max(a, b), lo = std::min(a, b);
      if (std::abs(n->r - c.r) < o.intensitySameSurface + 0.03 * c.r && hi - lo >= o.minIntensityJump &&
          hi >= o.minIntensityRatio * std::max(lo, 1.0))
        samples.push_back(0.5 * (pts[std::size_t(c.i)] + pts[std::size_t(n->i)]));
    }
  }
  const double link = o.depthLinkCells * cell;
  const SampleGrid lines(samples);
  for (const Eigen::Vector3d& p : samples) {
    const std::optional<Eigen::Vector3d> dir = lines.lineAt(p, std::max(0.05, link * p.norm()), o.depthMinNeighbours);
    if (dir && dir->isZero()) continue;  // a blob (texture, foliage): no edge
    out.push_back({p, dir.value_or(Eigen::Vector3d::Zero())});  // few neighbours: undirected
  }
}

}  // namespace

std::vector<EdgePoint> extractLidarEdges(const std::vector<Eigen::Vector3f>& cloud, const LidarEdgeOptions& o) {
  return extractLidarEdges(cloud, {}, o);
}

std::vector<EdgePoint> extractLidarEdges(const std::vector<Eigen::Vector3f>& cloud, const std::vector<float>& intensity,
                                         const LidarEdgeOptions& o) {
  const bool withIntensity = o.intensityEdges && intensity.size() == cloud.size();
  std::vector<float> validIntensity;
  std::unordered_map<Eigen::Vector3i, std::vector<Eigen::Vector3d>, KeyHash> voxels;
  std::vector<Eigen::Vector3d> valid;
  for (const auto& pf : cloud) {
    if (!pf.allFinite()) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    if (p.squaredNorm() < 1e-6) continue;  // "no return" placeholders
    voxels[(p / o.voxelSize).array().floor().cast<int>().matrix()].push_back(p);
    if (o.depthDiscontinuities || withIntensity) valid.push_back(p);
    if (withIntensity) validIntensity.push_back(intensity[std::size_t(&pf - cloud.data())]);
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
  if (withIntensity) intensityEdges(valid, validIntensity, o, edges);
  return edges;
}

}  // namespace thermomap::estimator

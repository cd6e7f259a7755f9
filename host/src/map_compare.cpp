#include "host/map_compare.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <nanoflann.hpp>

#include "core/error.hpp"
#include "core/trajectory.hpp"
#include "host/map_export.hpp"

namespace thermomap::host {

namespace {

struct Cloud {
  std::vector<Eigen::Vector3d> p;
  std::size_t kdtree_get_point_count() const { return p.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return p[i][static_cast<Eigen::Index>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::size_t>;

struct Index {
  Cloud cloud;
  std::unique_ptr<KdTree> tree;
  explicit Index(const std::vector<MapPoint>& points) {
    cloud.p.reserve(points.size());
    for (const MapPoint& m : points) cloud.p.emplace_back(m.position.x, m.position.y, m.position.z);
    if (cloud.p.empty()) return;
    tree = std::make_unique<KdTree>(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree->buildIndex();
  }
  // Nearest point: index and squared distance (index = size when the cloud is empty).
  std::pair<std::size_t, double> nearest(const Eigen::Vector3d& q) const {
    std::size_t i = cloud.p.size();
    double d2 = std::numeric_limits<double>::infinity();
    if (!cloud.p.empty()) tree->knnSearch(q.data(), 1, &i, &d2);
    return {i, d2};
  }
};

// Surface normals by PCA of the k nearest voxels; zero where the neighbourhood is not a surface.
std::vector<Eigen::Vector3d> normals(const Index& index, int k, double radius) {
  const auto& p = index.cloud.p;
  std::vector<Eigen::Vector3d> out(p.size(), Eigen::Vector3d::Zero());
  std::vector<std::size_t> ids(static_cast<std::size_t>(k));
  std::vector<double> d2(static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t n = index.tree->knnSearch(p[i].data(), static_cast<std::size_t>(k), ids.data(), d2.data());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::size_t used = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (d2[j] <= radius * radius) mean += p[ids[j]], ++used;
    if (used < 5) continue;
    mean /= double(used);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < n; ++j)
      if (d2[j] <= radius * radius) cov += (p[ids[j]] - mean) * (p[ids[j]] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    // A line (two tiny eigenvalues) has no normal.
    if (es.eigenvalues()[1] < 1e-3 * es.eigenvalues()[2]) continue;
    out[i] = es.eigenvectors().col(0);
  }
  return out;
}

struct Residuals {
  std::size_t partners = 0;  // within the distance (normal or not)
  std::size_t used = 0;      // with a normal, in the system
  double sumSq = 0;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
};

Residuals collect(const Index& ref, const std::vector<Eigen::Vector3d>& n, const std::vector<Eigen::Vector3d>& moving,
                  const Eigen::Isometry3d& T, double maxDistance) {
  Residuals r;
  for (const Eigen::Vector3d& m : moving) {
    const Eigen::Vector3d p = T * m;
    const auto [i, d2] = ref.nearest(p);
    if (i >= n.size() || d2 > maxDistance * maxDistance) continue;
    ++r.partners;
    if (n[i].isZero()) continue;
    const double e = n[i].dot(p - ref.cloud.p[i]);
    Eigen::Matrix<double, 6, 1> J;
    J << p.cross(n[i]), n[i];
    r.A += J * J.transpose();
    r.b -= J * e;
    r.sumSq += e * e;
    ++r.used;
  }
  return r;
}

double quantileSorted(const std::vector<double>& v, double q) {
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(q * double(v.size() - 1) + 0.5)];
}

}  // namespace

SessionMap readSession(const std::filesystem::path& dir) {
  SessionMap s;
  s.dir = dir;
  s.name = dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  if (!std::filesystem::is_directory(dir))
    throw InputError("session folder '" + dir.string() + "': not a folder (give output folders of thermomap map)");
  const auto ply = dir / "map.ply";
  if (!std::filesystem::exists(ply))
    throw InputError("session folder '" + dir.string() + "': no map.ply in it (is it an output folder of thermomap map?)");
  s.points = readMapPly(ply);
  if (s.points.empty()) throw InputError("session folder '" + dir.string() + "': map.ply has no points");
  const auto tum = dir / "trajectory.tum";
  if (std::filesystem::exists(tum)) s.trajectoryLength = Trajectory::readTum(tum).pathLength();
  return s;
}

Alignment alignMaps(const std::vector<MapPoint>& reference, const std::vector<MapPoint>& moving,
                    const Eigen::Isometry3d& initial, const AlignOptions& o) {
  if (reference.empty() || moving.empty()) throw InputError("align: a map has no points");
  const Index ref(reference);
  const std::vector<Eigen::Vector3d> n = normals(ref, o.normalNeighbours, 3 * o.voxelSize);
  std::vector<Eigen::Vector3d> mov;
  mov.reserve(moving.size());
  for (const MapPoint& m : moving) mov.emplace_back(m.position.x, m.position.y, m.position.z);

  Alignment a;
  a.T_ref_map = initial;
  double distance = o.maxDistance;
  for (int it = 0; it < o.iterations; ++it) {
    const Residuals r = collect(ref, n, mov, a.T_ref_map, distance);
    a.iterations = it + 1;
    if (r.used < 6) break;
    const Eigen::Matrix<double, 6, 1> x = r.A.ldlt().solve(r.b);
    if (!x.allFinite()) break;
    Eigen::Isometry3d dT = Eigen::Isometry3d::Identity();
    const double angle = x.head<3>().norm();
    if (angle > 0) dT.linear() = Eigen::AngleAxisd(angle, x.head<3>() / angle).toRotationMatrix();
    dT.translation() = x.tail<3>();
    a.T_ref_map = dT * a.T_ref_map;
    const bool small = angle < 1e-6 && x.tail<3>().norm() < 1e-6;
    if (small && distance <= o.finalDistance) break;
    distance = std::max(o.finalDistance, 0.75 * distance);
  }
  a.T_ref_map.linear() = Eigen::Quaterniond(a.T_ref_map.rotation()).normalized().toRotationMatrix();
  const Residuals last = collect(ref, n, mov, a.T_ref_map, o.finalDistance);
  a.overlap = double(last.partners) / double(mov.size());
  a.rms = last.used ? std::sqrt(last.sumSq / double(last.used)) : 0.0;
  if (a.overlap < o.minOverlap) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "%.1f%% of the voxels have a partner within %.3g m after alignment, at least %.0f%% needed",
                  100 * a.overlap, o.finalDistance, 100 * o.minOverlap);
    throw InputError(std::string("maps do not overlap: ") + msg);
  }
  return a;
}

std::vector<MapPoint> transformMap(const std::vector<MapPoint>& points, const Eigen::Isometry3d& T) {
  std::vector<MapPoint> out = points;
  for (MapPoint& p : out) {
    const Eigen::Vector3d q = T * Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    p.position = glm::vec3(float(q.x()), float(q.y()), float(q.z()));
  }
  return out;
}

TemperatureChange temperatureChange(const std::vector<MapPoint>& earlier, const std::vector<MapPoint>& later,
                                    double maxDistance) {
  TemperatureChange c;
  c.change.assign(later.size(), std::numeric_limits<float>::quiet_NaN());
  if (later.empty()) return c;
  const Index index(earlier);
  std::size_t matched = 0;
  std::vector<double> absChange;
  double sum = 0;
  for (std::size_t k = 0; k < later.size(); ++k) {
    const MapPoint& p = later[k];
    const auto [i, d2] = index.nearest({p.position.x, p.position.y, p.position.z});
    if (i >= earlier.size() || d2 > maxDistance * maxDistance) continue;
    ++matched;
    if (!std::isfinite(p.temperature) || !std::isfinite(earlier[i].temperature)) continue;
    c.change[k] = p.temperature - earlier[i].temperature;
    absChange.push_back(std::abs(double(c.change[k])));
    sum += double(c.change[k]);
  }
  c.matched = double(matched) / double(later.size());
  c.compared = absChange.size();
  if (!absChange.empty()) {
    std::sort(absChange.begin(), absChange.end());
    double s = 0;
    for (double v : absChange) s += v;
    c.meanAbs = s / double(absChange.size());
    c.medianAbs = quantileSorted(absChange, 0.5);
    c.p95Abs = quantileSorted(absChange, 0.95);
    c.mean = sum / double(absChange.size());
  }
  return c;
}

float temperatureQuantile(const std::vector<const std::vector<MapPoint>*>& maps, double q) {
  std::vector<float> t;
  for (const auto* m : maps)
    for (const MapPoint& p : *m)
      if (std::isfinite(p.temperature)) t.push_back(p.temperature);
  if (t.empty()) return std::numeric_limits<float>::quiet_NaN();
  const auto k = static_cast<std::size_t>(q * double(t.size() - 1) + 0.5);
  std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(k), t.end());
  return t[k];
}

}  // namespace thermomap::host

#include "estimator/lio/voxel_map.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

namespace thermomap::estimator {

struct VoxelMap::Node {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double half = 0;
  int depth = 0;
  std::vector<MapPoint> points;
  Plane plane;
  std::array<std::unique_ptr<Node>, 8> children;
  bool split = false, frozen = false, dirty = false;
  int newSinceFit = 0;
};

namespace {

using Node = VoxelMap::Node;

std::int64_t cell(double x, double size) { return static_cast<std::int64_t>(std::floor(x / size)); }

// 21 bits per axis (+-1e6 voxels): the map of a walk or a drive never comes near the limit.
std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::uint64_t mask = (1u << 21) - 1;
  return (static_cast<std::uint64_t>(x) & mask) | ((static_cast<std::uint64_t>(y) & mask) << 21) |
         ((static_cast<std::uint64_t>(z) & mask) << 42);
}

int childIndex(const Node& n, const Eigen::Vector3d& p) {
  return (p.x() > n.centre.x() ? 1 : 0) | (p.y() > n.centre.y() ? 2 : 0) | (p.z() > n.centre.z() ? 4 : 0);
}

Node* child(Node& n, int i) {
  if (!n.children[static_cast<std::size_t>(i)]) {
    auto c = std::make_unique<Node>();
    c->half = n.half / 2;
    c->depth = n.depth + 1;
    c->centre = n.centre + c->half * Eigen::Vector3d((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    n.children[static_cast<std::size_t>(i)] = std::move(c);
  }
  return n.children[static_cast<std::size_t>(i)].get();
}

void update(Node& n, const VoxelMapOptions& o) {
  const auto count = static_cast<int>(n.points.size());
  if (count < o.minPoints) return;
  const bool full = count >= o.maxPointsPerVoxel;
  // Refits after refitAfter new points, or a quarter of the node's points once it is large, so
  // fitting stays linear in the points a voxel ever receives.
  if (n.plane.valid && n.newSinceFit < std::max(o.refitAfter, count / 4) && !full) return;
  n.plane = fitPlane(n.points, o.planarity);
  n.newSinceFit = 0;
  if (!n.plane.valid && n.depth < o.maxDepth) {
    n.split = true;
    for (const MapPoint& p : n.points) {
      Node* c = child(n, childIndex(n, p.p));
      c->points.push_back(p);
      ++c->newSinceFit;
    }
    n.points.clear();
    n.points.shrink_to_fit();
    for (auto& c : n.children)
      if (c) update(*c, o);
    return;
  }
  if (full) {  // plane (or its absence) is settled: keep it, forget the points
    n.frozen = true;
    n.points.clear();
    n.points.shrink_to_fit();
  }
}

void countNode(const Node& n, std::size_t& planes, std::size_t& points, std::vector<Eigen::Vector3f>* centres) {
  if (n.plane.valid && !n.split) {
    ++planes;
    if (centres) centres->push_back(n.plane.centre.cast<float>());
  }
  points += n.points.size();
  for (const auto& c : n.children)
    if (c) countNode(*c, planes, points, centres);
}

}  // namespace

double Plane::distanceVariance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d a = p - centre;
  return a.dot(covNormal * a) + normal.dot(covCentre * normal) - 2 * a.dot(covNormalCentre * normal);
}

Plane fitPlane(const std::vector<MapPoint>& points, double planarity) {
  Plane plane;
  const auto n = static_cast<double>(points.size());
  plane.points = static_cast<int>(points.size());
  if (points.size() < 3) return plane;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const MapPoint& p : points) c += p.p;
  c /= n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const MapPoint& p : points) scatter += (p.p - c) * (p.p - c).transpose();
  scatter /= n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  const Eigen::Matrix3d U = eig.eigenvectors();
  plane.normal = U.col(0);
  plane.centre = c;
  plane.minEigen = lambda(0);
  plane.radius = 3 * std::sqrt(std::max(lambda(2), 0.0));
  plane.valid = lambda(0) < planarity && lambda(1) - lambda(0) > 1e-10;
  if (!plane.valid) return plane;
  // d u0 = sum_k u_k u_k^T dA u0 / (l0 - lk), with dA = (d dp^T + dp d^T) / N for a point
  // moved by dp (d = p - c); the centroid moves by dp / N.
  const Eigen::Vector3d u0 = U.col(0);
  for (const MapPoint& p : points) {
    const Eigen::Vector3d d = p.p - c;
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    for (int k = 1; k < 3; ++k) {
      const Eigen::Vector3d uk = U.col(k);
      J += uk * (uk.dot(d) * u0.transpose() + u0.dot(d) * uk.transpose()) / (n * (lambda(0) - lambda(k)));
    }
    const Eigen::Matrix3d JS = J * p.cov;
    plane.covNormal += JS * J.transpose();
    plane.covNormalCentre += JS / n;
    plane.covCentre += p.cov / (n * n);
  }
  return plane;
}

VoxelMap::VoxelMap(const VoxelMapOptions& options) : options_(options) {}
VoxelMap::~VoxelMap() = default;
VoxelMap::VoxelMap(VoxelMap&&) noexcept = default;
VoxelMap& VoxelMap::operator=(VoxelMap&&) noexcept = default;

void VoxelMap::insert(const std::vector<MapPoint>& points) {
  const double size = options_.voxelSize;
  std::vector<Node*> touched;
  for (const MapPoint& p : points) {
    const std::int64_t x = cell(p.p.x(), size), y = cell(p.p.y(), size), z = cell(p.p.z(), size);
    std::unique_ptr<Node>& root = roots_[key(x, y, z)];
    if (!root) {
      root = std::make_unique<Node>();
      root->half = size / 2;
      root->centre = (Eigen::Vector3d(static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)) +
                      Eigen::Vector3d::Constant(0.5)) *
                     size;
    }
    Node* n = root.get();
    while (n->split) n = child(*n, childIndex(*n, p.p));
    if (n->frozen) continue;
    n->points.push_back(p);
    ++n->newSinceFit;
    if (!n->dirty) {
      n->dirty = true;
      touched.push_back(n);
    }
  }
  for (Node* n : touched) {
    n->dirty = false;
    update(*n, options_);
  }
}

bool VoxelMap::match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double gate, PlaneMatch& out) const {
  const double size = options_.voxelSize;
  const std::int64_t c[3] = {cell(p.x(), size), cell(p.y(), size), cell(p.z(), size)};
  // The point's own root voxel, and the neighbour across each face it is close to.
  std::array<std::uint64_t, 4> keys{};
  int count = 0;
  keys[static_cast<std::size_t>(count++)] = key(c[0], c[1], c[2]);
  for (int axis = 0; axis < 3; ++axis) {
    const double f = p(axis) / size - static_cast<double>(c[axis]);
    if (f > 0.25 && f < 0.75) continue;
    std::int64_t q[3] = {c[0], c[1], c[2]};
    q[axis] += f <= 0.25 ? -1 : 1;
    keys[static_cast<std::size_t>(count++)] = key(q[0], q[1], q[2]);
  }
  double bestScore = -1e300;
  bool found = false;
  for (int i = 0; i < count; ++i) {
    const auto it = roots_.find(keys[static_cast<std::size_t>(i)]);
    if (it == roots_.end()) continue;
    const Node* n = it->second.get();
    while (n && n->split) n = n->children[static_cast<std::size_t>(childIndex(*n, p))].get();
    if (!n || !n->plane.valid) continue;
    const Plane& plane = n->plane;
    const Eigen::Vector3d a = p - plane.centre;
    const double r = plane.normal.dot(a);
    if (a.squaredNorm() - r * r > plane.radius * plane.radius) continue;
    const double var = plane.distanceVariance(p) + plane.normal.dot(cov * plane.normal);
    if (!(var > 0) || r * r > gate * gate * var) continue;
    const double score = -0.5 * r * r / var - 0.5 * std::log(var);
    if (score > bestScore) {
      bestScore = score;
      out = PlaneMatch{&plane, r, var};
      found = true;
    }
  }
  return found;
}

void VoxelMap::dropFarVoxels(const Eigen::Vector3d& centre) {
  const double limit2 = options_.maxDistance * options_.maxDistance;
  for (auto it = roots_.begin(); it != roots_.end();) {
    if ((it->second->centre - centre).squaredNorm() > limit2) it = roots_.erase(it);
    else ++it;
  }
}

std::size_t VoxelMap::rootVoxels() const { return roots_.size(); }

std::size_t VoxelMap::planes() const {
  std::size_t planes = 0, points = 0;
  for (const auto& [k, n] : roots_) countNode(*n, planes, points, nullptr);
  return planes;
}

std::size_t VoxelMap::storedPoints() const {
  std::size_t planes = 0, points = 0;
  for (const auto& [k, n] : roots_) countNode(*n, planes, points, nullptr);
  return points;
}

std::vector<Eigen::Vector3f> VoxelMap::planeCentres() const {
  std::vector<Eigen::Vector3f> centres;
  std::size_t planes = 0, points = 0;
  for (const auto& [k, n] : roots_) countNode(*n, planes, points, &centres);
  return centres;
}

}  // namespace thermomap::estimator

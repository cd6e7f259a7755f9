#include "drivers/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.hpp"
#include "sim/texture.hpp"

namespace thermomap::drivers::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-7;  // rays leaving a surface ignore hits closer than this

// Slab test; returns the entry distance and its axis, or tNear > tFar when missed.
inline bool slab(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o,
                 const Eigen::Vector3d& inv, double tMax, double& tNear, int& axis) {
  tNear = -kInf;
  double tFar = tMax;
  axis = 0;
  for (int a = 0; a < 3; ++a) {
    double t0 = (lo[a] - o[a]) * inv[a], t1 = (hi[a] - o[a]) * inv[a];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > tNear) {
      tNear = t0;
      axis = a;
    }
    tFar = std::min(tFar, t1);
  }
  return tNear <= tFar && tNear > kEps;
}

}  // namespace

Eigen::Vector3d FaceGrid::normal() const {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  return n;
}

int Scene::addMaterial(Material m) {
  materials_.push_back(std::move(m));
  return static_cast<int>(materials_.size()) - 1;
}

int Scene::addBox(const Box& box) {
  if (!(box.hi.array() > box.lo.array()).all()) throw InputError("scene: box with empty extent");
  if (box.material < 0 || box.material >= static_cast<int>(materials_.size()))
    throw InputError("scene: box material index out of range");
  boxes_.push_back(box);
  return static_cast<int>(boxes_.size()) - 1;
}

void Scene::finalize() {
  faces_.clear();
  spheres_.clear();
  for (int b = 0; b < static_cast<int>(boxes_.size()); ++b) {
    const Box& box = boxes_[static_cast<std::size_t>(b)];
    const Eigen::Vector3d c = 0.5 * (box.lo + box.hi);
    spheres_.emplace_back(c.x(), c.y(), c.z(), 0.5 * (box.hi - box.lo).norm());
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, 1}) {
        FaceGrid f;
        f.box = b;
        f.axis = axis;
        f.sign = sign;
        f.uAxis = (axis + 1) % 3;
        f.vAxis = (axis + 2) % 3;
        f.origin = box.lo;
        if (sign > 0) f.origin[axis] = box.hi[axis];
        const double lu = box.hi[f.uAxis] - box.lo[f.uAxis], lv = box.hi[f.vAxis] - box.lo[f.vAxis];
        // Faces that look into the ground are never seen: one cell keeps the mesh small.
        const bool hidden = axis == 2 && sign < 0 && box.lo.z() <= 1e-6;
        f.nu = hidden ? 1 : std::max(1, static_cast<int>(std::ceil(lu / box.cell - 1e-9)));
        f.nv = hidden ? 1 : std::max(1, static_cast<int>(std::ceil(lv / box.cell - 1e-9)));
        f.du = lu / f.nu;
        f.dv = lv / f.nv;
        f.invDu = 1.0 / f.du;
        f.invDv = 1.0 / f.dv;
        const std::size_t n = static_cast<std::size_t>((f.nu + 1) * (f.nv + 1));
        f.temperature.assign(n, 0.0f);
        f.sunlight.assign(n, 0.0f);
        faces_.push_back(std::move(f));
      }
  }
  nodes_.clear();
  order_.resize(boxes_.size());
  std::iota(order_.begin(), order_.end(), 0);
  if (!boxes_.empty()) build(0, static_cast<int>(boxes_.size()));
}

int Scene::build(int first, int count) {
  Node node;
  node.lo = Eigen::Vector3d::Constant(kInf);
  node.hi = Eigen::Vector3d::Constant(-kInf);
  Eigen::Vector3d clo = node.lo, chi = node.hi;
  for (int i = first; i < first + count; ++i) {
    const Box& b = boxes_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])];
    node.lo = node.lo.cwiseMin(b.lo);
    node.hi = node.hi.cwiseMax(b.hi);
    const Eigen::Vector3d c = 0.5 * (b.lo + b.hi);
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 2) {
    nodes_[static_cast<std::size_t>(index)].first = first;
    nodes_[static_cast<std::size_t>(index)].count = count;
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const auto begin = order_.begin() + first;
  std::nth_element(begin, begin + count / 2, begin + count, [&](int a, int b) {
    return boxes_[static_cast<std::size_t>(a)].lo[axis] + boxes_[static_cast<std::size_t>(a)].hi[axis] <
           boxes_[static_cast<std::size_t>(b)].lo[axis] + boxes_[static_cast<std::size_t>(b)].hi[axis];
  });
  const int left = build(first, count / 2);
  const int right = build(first + count / 2, count - count / 2);
  nodes_[static_cast<std::size_t>(index)].left = left;
  nodes_[static_cast<std::size_t>(index)].right = right;
  return index;
}

Hit Scene::finishHit(double t, int box, int axis, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  Hit h;
  if (box < 0) return h;
  h.t = t;
  h.box = box;
  h.point = origin + t * dir;
  // The ray enters through the face of the slab that bounded it last; it faces the ray.
  const Box& b = boxes_[static_cast<std::size_t>(box)];
  const int sign = dir[axis] > 0 ? -1 : 1;
  h.point[axis] = sign > 0 ? b.hi[axis] : b.lo[axis];  // exactly on the plane
  h.face = box * 6 + axis * 2 + (sign > 0 ? 1 : 0);
  h.normal = Eigen::Vector3d::Zero();
  h.normal[axis] = sign;
  return h;
}

Hit Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const {
  if (nodes_.empty()) return {};
  const Eigen::Vector3d inv = dir.cwiseInverse();
  double best = tMax;
  int bestBox = -1, bestAxis = 0;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
    double tn;
    int ax;
    // Node boxes may contain the origin: accept tn <= 0 for them.
    {
      double t0 = -kInf, t1 = best;
      for (int a = 0; a < 3; ++a) {
        double u0 = (n.lo[a] - origin[a]) * inv[a], u1 = (n.hi[a] - origin[a]) * inv[a];
        if (u0 > u1) std::swap(u0, u1);
        t0 = std::max(t0, u0);
        t1 = std::min(t1, u1);
      }
      if (t0 > t1 || t1 < kEps) continue;
    }
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const int b = order_[static_cast<std::size_t>(i)];
        const Box& box = boxes_[static_cast<std::size_t>(b)];
        if (slab(box.lo, box.hi, origin, inv, best, tn, ax) && tn < best) {
          best = tn;
          bestBox = b;
          bestAxis = ax;
        }
      }
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return finishHit(best, bestBox, bestAxis, origin, dir);
}

bool Scene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const {
  return intersect(origin, dir, tMax).valid();
}

Hit Scene::intersectBoxes(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax,
                          const std::vector<Candidate>& candidates) const {
  const Eigen::Vector3d inv = dir.cwiseInverse();
  double best = tMax, tn;
  int bestBox = -1, bestAxis = 0, ax;
  for (const Candidate& c : candidates) {
    if (c.bound >= best) break;  // sorted: no farther box can be nearer
    const Box& box = boxes_[static_cast<std::size_t>(c.box)];
    if (slab(box.lo, box.hi, origin, inv, best, tn, ax) && tn < best) {
      best = tn;
      bestBox = c.box;
      bestAxis = ax;
    }
  }
  return finishHit(best, bestBox, bestAxis, origin, dir);
}

void Scene::coneCandidates(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double halfAngle,
                           std::vector<Candidate>& out) const {
  out.clear();
  for (int b = 0; b < static_cast<int>(spheres_.size()); ++b) {
    const Eigen::Vector4d& s = spheres_[static_cast<std::size_t>(b)];
    const Eigen::Vector3d w = s.head<3>() - apex;
    const double d = w.norm();
    const bool inside = d <= s.w();
    if (!inside && std::acos(std::clamp(w.dot(axis) / d, -1.0, 1.0)) > halfAngle + std::asin(s.w() / d)) continue;
    const Box& box = boxes_[static_cast<std::size_t>(b)];
    const double bound = (apex - apex.cwiseMax(box.lo).cwiseMin(box.hi)).norm();  // 0 when inside
    out.push_back({bound, b});
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.bound < b.bound; });
}

double Scene::distanceToSurface(const Eigen::Vector3d& p) const {
  double best = kInf;
  for (const Box& b : boxes_) {
    const Eigen::Vector3d q = p - p.cwiseMax(b.lo).cwiseMin(b.hi);
    const double outside = q.norm();
    const double d = outside > 0 ? outside : std::min((p - b.lo).minCoeff(), (b.hi - p).minCoeff());
    best = std::min(best, d);
  }
  return best;
}

double Scene::interpolate(const FaceGrid& f, const std::vector<float>& field, const Eigen::Vector3d& p) const {
  // Points lie on the face, so fu, fv >= 0 up to rounding: truncation is floor here.
  const double fu = std::max(0.0, (p[f.uAxis] - f.origin[f.uAxis]) * f.invDu);
  const double fv = std::max(0.0, (p[f.vAxis] - f.origin[f.vAxis]) * f.invDv);
  const int i = std::min(static_cast<int>(fu), f.nu - 1);
  const int j = std::min(static_cast<int>(fv), f.nv - 1);
  const double a = std::clamp(fu - i, 0.0, 1.0), b = std::clamp(fv - j, 0.0, 1.0);
  const int row = f.nu + 1;
  auto at = [&](int di, int dj) { return static_cast<double>(field[static_cast<std::size_t>(i + di + (j + dj) * row)]); };
  if (a + b <= 1) return at(0, 0) * (1 - a - b) + at(1, 0) * a + at(0, 1) * b;
  return at(1, 1) * (a + b - 1) + at(1, 0) * (1 - b) + at(0, 1) * (1 - a);
}

Eigen::Vector3d Scene::albedoAt(const Hit& hit) const {
  const FaceGrid& f = faces_[static_cast<std::size_t>(hit.face)];
  const Material& m = materials_[static_cast<std::size_t>(boxes_[static_cast<std::size_t>(hit.box)].material)];
  Eigen::Vector3d albedo = textureAlbedo(m, hit.point, f.axis);
  // Decals are tested for every pixel: reject by squared distance / bounding box first.
  for (const Stain& s : stains) {
    const double d2 = (hit.point - s.centre).squaredNorm();
    if (d2 < s.radius * s.radius) albedo *= 0.7 + 0.3 * std::sqrt(d2) / s.radius;
  }
  for (const Crack& c : cracks) {
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(c.halfWidth);
    if ((hit.point.array() < (c.a.cwiseMin(c.b) - margin).array()).any() ||
        (hit.point.array() > (c.a.cwiseMax(c.b) + margin).array()).any())
      continue;
    const Eigen::Vector3d ab = c.b - c.a;
    const double t = std::clamp((hit.point - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    if ((hit.point - (c.a + t * ab)).norm() < c.halfWidth) albedo *= 0.2;
  }
  return albedo;
}

SurfaceSample Scene::sample(const Hit& hit) const {
  SurfaceSample s;
  const FaceGrid& f = faces_[static_cast<std::size_t>(hit.face)];
  s.temperature = interpolate(f, f.temperature, hit.point);
  s.sunlight = interpolate(f, f.sunlight, hit.point);
  s.albedo = albedoAt(hit);
  s.material = &materials_[static_cast<std::size_t>(boxes_[static_cast<std::size_t>(hit.box)].material)];
  return s;
}

}  // namespace thermomap::drivers::sim

#include "drivers/sim/scene_zones.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/primitive_surfaces.hpp"

namespace thermomap::drivers::sim {
namespace {

// The corners and edges of a flat or meshed primitive, in S.
std::vector<Eigen::Vector3d> pointsOf(const Primitive& p) {
  if (const Mesh* m = std::get_if<Mesh>(&p)) return m->vertices;
  std::vector<Eigen::Vector3d> out;
  for (const PlanarFace& f : planarFaces(p)) {
    out.push_back(f.origin);
    out.push_back(f.origin + f.u);
    out.push_back(f.origin + f.v);
    if (!f.triangle) out.push_back(f.origin + f.u + f.v);
  }
  return out;
}

// Points -> the upright box turned by yawDeg that holds them, in the same frame.
ZoneBox boxAround(const std::vector<Eigen::Vector3d>& points, double yawDeg) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yawDeg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = R.transpose() * p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector3d centre = R * (0.5 * (lo + hi)), half = 0.5 * (hi - lo);
  return {centre - half, centre + half, yawDeg};
}

double volume(const ZoneBox& b) { return (b.max - b.min).prod(); }

// The tightest turned box among the yaws of the points' horizontal edges (a roof's eave, a
// mesh's walls), and the axis-aligned one.
ZoneBox tightBox(const std::vector<Eigen::Vector3d>& points) {
  ZoneBox best = boxAround(points, 0);
  for (std::size_t i = 0; i < std::min<std::size_t>(points.size(), 64); ++i)
    for (std::size_t j = i + 1; j < points.size() && j < i + 8; ++j) {
      const Eigen::Vector2d d = (points[j] - points[i]).head<2>();
      if (d.norm() < 1e-6) continue;
      const ZoneBox b = boxAround(points, std::atan2(d.y(), d.x()) * 180 / M_PI);
      if (volume(b) < volume(best)) best = b;
    }
  return best;
}

// The primitive's shape in S, before the margin; its volume for the order.
std::variant<ZoneBox, ZoneCylinder> shapeOf(const Primitive& p, double& size) {
  if (const Box* b = std::get_if<Box>(&p)) {
    size = (b->hi - b->lo).prod();
    return ZoneBox{b->lo, b->hi, b->yawDeg};
  }
  if (const Cylinder* c = std::get_if<Cylinder>(&p)) {
    size = M_PI * c->radius * c->radius * (c->b - c->a).norm();
    return ZoneCylinder{c->a, c->b, c->radius};
  }
  const ZoneBox b = tightBox(pointsOf(p));
  size = volume(b);
  return b;
}

// Into W (a turn about z and a shift), grown by the margin.
std::variant<ZoneBox, ZoneCylinder> placed(std::variant<ZoneBox, ZoneCylinder> shape, const Eigen::Isometry3d& T_W_S,
                                           double margin) {
  const double yawW = std::atan2(T_W_S.linear()(1, 0), T_W_S.linear()(0, 0)) * 180 / M_PI;
  if (ZoneBox* b = std::get_if<ZoneBox>(&shape)) {
    const Eigen::Vector3d centre = T_W_S * (0.5 * (b->min + b->max)), half = 0.5 * (b->max - b->min);
    const Eigen::Vector3d grown = half + Eigen::Vector3d::Constant(margin);
    return ZoneBox{centre - grown, centre + grown, b->yawDeg + yawW};
  }
  ZoneCylinder c = std::get<ZoneCylinder>(shape);
  const Eigen::Vector3d u = (c.b - c.a).normalized();
  return ZoneCylinder{T_W_S * (c.a - margin * u), T_W_S * (c.b + margin * u), c.radius + margin};
}

const char* kindName(const Primitive& p) {
  static constexpr const char* names[] = {"box", "cylinder", "plane", "prism", "mesh"};
  return names[p.index()];
}

}  // namespace

EmissivityZones sceneEmissivityZones(const Simulator& sim, double margin) {
  const Scene& scene = sim.setup().scene;
  struct Sized {
    double size;
    EmissivityZone zone;
  };
  std::vector<Sized> sized;
  for (std::size_t i = 0; i < scene.primitives().size(); ++i) {
    const Primitive& p = scene.primitives()[i];
    const Material& m = scene.materials()[static_cast<std::size_t>(baseOf(p).material)];
    Sized s{};
    s.zone.name = m.name + " " + kindName(p) + " " + std::to_string(i);
    s.zone.emissivity = m.emissivity;
    s.zone.shape = placed(shapeOf(p, s.size), sim.T_W_S(), margin);
    sized.push_back(std::move(s));
  }
  std::stable_sort(sized.begin(), sized.end(), [](const Sized& a, const Sized& b) { return a.size < b.size; });
  EmissivityZones zones;
  zones.reflectedC = sim.environment().reflectedTemperature;
  for (Sized& s : sized) zones.zones.push_back(std::move(s.zone));
  return zones;
}

}  // namespace thermomap::drivers::sim

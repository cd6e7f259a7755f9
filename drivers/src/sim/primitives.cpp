#include "drivers/sim/primitives.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/primitive_surfaces.hpp"

namespace thermomap::drivers::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// Distance to the planar region origin + s u + t v with s, t >= 0 and s + t <= 1 (triangle) or
// s, t <= 1 (parallelogram).
double planarDistance(const PlanarFace& f, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - f.origin;
  const double uu = f.u.dot(f.u), uv = f.u.dot(f.v), vv = f.v.dot(f.v);
  const double det = uu * vv - uv * uv;
  const double du = d.dot(f.u), dv = d.dot(f.v);
  const double s = (vv * du - uv * dv) / det, t = (uu * dv - uv * du) / det;
  const bool in = s >= 0 && t >= 0 && (f.triangle ? s + t <= 1 : s <= 1 && t <= 1);
  if (in) return std::abs(d.dot(f.u.cross(f.v).normalized()));
  const Eigen::Vector3d o = f.origin, a = o + f.u, b = o + f.v;
  double best = std::min(segmentDistance(p, o, a), segmentDistance(p, o, b));
  if (f.triangle) return std::min(best, segmentDistance(p, a, b));
  const Eigen::Vector3d c = a + f.v;
  return std::min({best, segmentDistance(p, a, c), segmentDistance(p, b, c)});
}

double boxDistance(const Box& box, const Eigen::Vector3d& p, bool& inside) {
  const Eigen::Vector3d h = 0.5 * (box.hi - box.lo);
  const Eigen::Vector3d q = (boxAxes(box).transpose() * (p - boxCentre(box))).cwiseAbs() - h;
  inside = (q.array() < 0).all();
  return inside ? -q.maxCoeff() : q.cwiseMax(0.0).norm();
}

// Axial and radial offsets of p from a cylinder: s along the axis from a, r from the axis.
void cylinderCoords(const Cylinder& c, const Eigen::Vector3d& p, double& s, double& r, double& length) {
  const Eigen::Vector3d ab = c.b - c.a;
  length = ab.norm();
  s = (p - c.a).dot(ab) / length;
  r = (p - c.a - s * ab / length).norm();
}

double cylinderDistance(const Cylinder& c, const Eigen::Vector3d& p) {
  double s, r, length;
  cylinderCoords(c, p, s, r, length);
  const double out = std::max(-s, s - length);  // > 0 beyond an end
  const double dr = r - c.radius;
  if (!c.caps) return out <= 0 ? std::abs(dr) : std::hypot(dr, out);
  if (out <= 0 && dr <= 0) return std::min(-dr, -out);
  return std::hypot(std::max(dr, 0.0), std::max(out, 0.0));
}

double triangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
  return planarDistance({a, b - a, c - a, Eigen::Vector3d::Zero(), true}, p);
}

}  // namespace

Eigen::Matrix3d boxAxes(const Box& box) {
  return Eigen::AngleAxisd(box.yawDeg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

std::vector<PlanarFace> planarFaces(const Primitive& primitive) {
  std::vector<PlanarFace> faces;
  if (const Box* box = std::get_if<Box>(&primitive)) {
    const Eigen::Matrix3d R = boxAxes(*box);
    const Eigen::Vector3d size = box->hi - box->lo;
    const Eigen::Vector3d lo = boxCentre(*box) - R * (0.5 * size);  // the local lo corner
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, 1}) {
        const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
        PlanarFace f;
        f.origin = lo + (sign > 0 ? size[axis] : 0.0) * R.col(axis);
        f.u = size[ua] * R.col(ua);
        f.v = size[va] * R.col(va);
        f.normal = sign * R.col(axis);
        faces.push_back(f);
      }
  } else if (const Plane* plane = std::get_if<Plane>(&primitive)) {
    Eigen::Vector3d n = plane->u.cross(plane->v).normalized();
    if (n.z() < -1e-9) n = -n;
    faces.push_back({plane->origin, plane->u, plane->v, n, false});
  } else if (const Prism* prism = std::get_if<Prism>(&primitive)) {
    const auto& q = prism->profile;
    const Eigen::Vector3d& e = prism->extrusion;
    const Eigen::Vector3d centroid = (q[0] + q[1] + q[2]) / 3 + 0.5 * e;
    const auto outward = [&](PlanarFace f) {
      f.normal = f.u.cross(f.v).normalized();
      if (f.normal.dot(f.origin - centroid) < 0) f.normal = -f.normal;
      return f;
    };
    faces.push_back(outward({q[0], q[1] - q[0], q[2] - q[0], {}, true}));
    faces.push_back(outward({q[0] + e, q[1] - q[0], q[2] - q[0], {}, true}));
    for (int k = 0; k < 3; ++k) faces.push_back(outward({q[static_cast<std::size_t>(k)], q[static_cast<std::size_t>((k + 1) % 3)] - q[static_cast<std::size_t>(k)], e, {}, false}));
  }
  return faces;
}

std::vector<Surface> surfacesOf(const Primitive& primitive) {
  const PrimitiveBase& base = baseOf(primitive);
  std::vector<Surface> out;
  if (const Cylinder* c = std::get_if<Cylinder>(&primitive)) {
    out.push_back(cylinderSideSurface(c->a, c->b, c->radius, base.cell));
    if (c->caps) {
      const Eigen::Vector3d w = (c->b - c->a).normalized();
      out.push_back(discSurface(c->a, -w, c->radius, base.cell));
      out.push_back(discSurface(c->b, w, c->radius, base.cell));
    }
  } else if (const Mesh* m = std::get_if<Mesh>(&primitive)) {
    out.push_back(meshSurface(m->vertices, m->triangles));
  } else {
    const Box* box = std::get_if<Box>(&primitive);
    int index = 0;
    for (const PlanarFace& f : planarFaces(primitive)) {
      // A box's face that looks into the ground is never seen: one cell keeps the mesh small.
      const bool hidden = box && index == 4 && std::min(box->lo.z(), box->hi.z()) <= 1e-6;
      out.push_back(parallelogramSurface(f.origin, f.u, f.v, f.normal, hidden ? 1e9 : base.cell, f.triangle));
      ++index;
    }
  }
  return out;
}

double distanceTo(const Primitive& primitive, const Eigen::Vector3d& p) {
  if (const Box* box = std::get_if<Box>(&primitive)) {
    bool in = false;
    return boxDistance(*box, p, in);
  }
  if (const Cylinder* c = std::get_if<Cylinder>(&primitive)) return cylinderDistance(*c, p);
  if (const Mesh* m = std::get_if<Mesh>(&primitive)) {
    double best = kInf;
    for (const auto& t : m->triangles)
      best = std::min(best, triangleDistance(p, m->vertices[static_cast<std::size_t>(t[0])],
                                             m->vertices[static_cast<std::size_t>(t[1])], m->vertices[static_cast<std::size_t>(t[2])]));
    return best;
  }
  double best = kInf;
  for (const PlanarFace& f : planarFaces(primitive)) best = std::min(best, planarDistance(f, p));
  return best;
}

bool inside(const Primitive& primitive, const Eigen::Vector3d& p, double margin) {
  if (const Box* box = std::get_if<Box>(&primitive)) {
    bool in = false;
    const double d = boxDistance(*box, p, in);
    return in && d > margin;
  }
  if (const Cylinder* c = std::get_if<Cylinder>(&primitive)) {
    if (!c->caps) return false;
    double s, r, length;
    cylinderCoords(*c, p, s, r, length);
    return s > margin && s < length - margin && r < c->radius - margin;
  }
  if (std::holds_alternative<Prism>(primitive)) {
    for (const PlanarFace& f : planarFaces(primitive))
      if ((p - f.origin).dot(f.normal) > -margin) return false;
    return true;
  }
  return false;
}

void boundsOf(const Primitive& primitive, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = Eigen::Vector3d::Constant(kInf);
  hi = Eigen::Vector3d::Constant(-kInf);
  const auto add = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  if (const Cylinder* c = std::get_if<Cylinder>(&primitive)) {
    const Eigen::Vector3d w = (c->b - c->a).normalized();
    const Eigen::Vector3d reach = c->radius * (Eigen::Vector3d::Ones() - w.cwiseProduct(w)).cwiseMax(0.0).cwiseSqrt();
    for (const Eigen::Vector3d& e : {c->a, c->b}) {
      add(e - reach);
      add(e + reach);
    }
  } else if (const Mesh* m = std::get_if<Mesh>(&primitive)) {
    for (const Eigen::Vector3d& v : m->vertices) add(v);
  } else {
    for (const PlanarFace& f : planarFaces(primitive)) {
      add(f.origin);
      add(f.origin + f.u);
      add(f.origin + f.v);
      add(f.origin + f.u + f.v);
    }
  }
}

}  // namespace thermomap::drivers::sim

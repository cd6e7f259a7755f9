#include "drivers/sim/surface.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace thermomap::drivers::sim {
namespace {

constexpr double kTwoPi = 2 * M_PI;

int cellsAlong(double length, double cell, int least = 1) {
  return std::max(least, static_cast<int>(std::ceil(length / cell - 1e-9)));
}

// Two triangles per grid cell, in the order the header documents.
void gridTriangles(Surface& s) {
  const std::int32_t row = s.nu + 1;
  s.triangles.clear();
  for (std::int32_t j = 0; j < s.nv; ++j)
    for (std::int32_t i = 0; i < s.nu; ++i) {
      const std::int32_t v00 = i + j * row, v10 = v00 + 1, v01 = v00 + row, v11 = v01 + 1;
      s.triangles.push_back({v00, v10, v01});
      s.triangles.push_back({v10, v11, v01});
    }
  s.visible.assign(s.triangles.size(), 1);
  for (std::size_t k = 0; k < s.triangles.size(); ++k) {  // the centre of a disc: no area
    const auto& t = s.triangles[k];
    const Eigen::Vector3d& a = s.vertices[static_cast<std::size_t>(t[0])];
    const double area = (s.vertices[static_cast<std::size_t>(t[1])] - a).cross(s.vertices[static_cast<std::size_t>(t[2])] - a).norm();
    if (area < 1e-12) s.visible[k] = 0;
  }
}

void zeroFields(Surface& s) {
  s.temperature.assign(s.vertices.size(), 0.0f);
  s.sunlight.assign(s.vertices.size(), 0.0f);
}

// Two unit vectors completing `axis` to a right-handed frame.
void frameAround(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d helper = std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  e1 = helper.cross(axis).normalized();
  e2 = axis.cross(e1);
}

double angleOf(const Surface& s, const Eigen::Vector3d& d) {
  double theta = std::atan2(d.dot(s.e2), d.dot(s.e1));
  if (theta < 0) theta += kTwoPi;
  return theta;
}

}  // namespace

Eigen::Vector2d Surface::gridCoords(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - origin;
  switch (shape) {
    case SurfaceShape::CylinderSide: return {angleOf(*this, d) / kTwoPi * nu, d.dot(axis) / length * nv};
    case SurfaceShape::Disc: {
      const Eigen::Vector3d r = d - d.dot(axis) * axis;
      return {r.norm() / radius * nu, angleOf(*this, r) / kTwoPi * nv};
    }
    default: return {d.dot(dualU) * nu, d.dot(dualV) * nv};
  }
}

void Surface::locate(const Eigen::Vector3d& p, int& triangle, Eigen::Vector3d& weights) const {
  const Eigen::Vector2d f = gridCoords(p);
  const double fu = std::clamp(f.x(), 0.0, static_cast<double>(nu)), fv = std::clamp(f.y(), 0.0, static_cast<double>(nv));
  const int i = std::min(static_cast<int>(fu), nu - 1), j = std::min(static_cast<int>(fv), nv - 1);
  const double a = fu - i, b = fv - j;
  const int cell = i + j * nu;
  if (a + b <= 1) {
    triangle = 2 * cell;
    weights = {1 - a - b, a, b};  // v00 v10 v01
  } else {
    triangle = 2 * cell + 1;
    weights = {1 - b, a + b - 1, 1 - a};  // v10 v11 v01
  }
}

double Surface::interpolate(const std::vector<float>& field, int triangle, const Eigen::Vector3d& w) const {
  const auto& t = triangles[static_cast<std::size_t>(triangle)];
  const auto at = [&](int k) { return static_cast<double>(field[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])]); };
  return w[0] * at(0) + w[1] * at(1) + w[2] * at(2);
}

Surface parallelogramSurface(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& normal, double cell, bool triangle) {
  Surface s;
  s.shape = triangle ? SurfaceShape::Triangle : SurfaceShape::Parallelogram;
  s.origin = origin;
  s.edgeU = u;
  s.edgeV = v;
  s.axis = normal;
  s.nu = cellsAlong(u.norm(), cell);
  s.nv = cellsAlong(v.norm(), cell);
  // A triangle's hypotenuse must follow the cells' diagonals: as many cells along both edges.
  if (triangle) s.nu = s.nv = std::max(s.nu, s.nv);
  // Dual basis: d.dot(dualU) recovers a for d = a u + b v (u and v need not be orthogonal).
  Eigen::Matrix<double, 3, 2> M;
  M << u, v;
  const Eigen::Matrix<double, 2, 3> pinv = (M.transpose() * M).inverse() * M.transpose();
  s.dualU = pinv.row(0).transpose();
  s.dualV = pinv.row(1).transpose();
  for (int j = 0; j <= s.nv; ++j)
    for (int i = 0; i <= s.nu; ++i) {
      s.vertices.push_back(origin + (static_cast<double>(i) / s.nu) * u + (static_cast<double>(j) / s.nv) * v);
      s.normals.push_back(normal);
    }
  gridTriangles(s);
  if (triangle)  // only the cells below the diagonal a + b = 1, and the lower half of those on it
    for (int j = 0; j < s.nv; ++j)
      for (int i = 0; i < s.nu; ++i) {
        const std::size_t k = static_cast<std::size_t>(2 * (i + j * s.nu));
        if (i + j > s.nu - 1) s.visible[k] = 0;
        if (i + j >= s.nu - 1) s.visible[k + 1] = 0;
      }
  zeroFields(s);
  return s;
}

Surface cylinderSideSurface(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, double cell) {
  Surface s;
  s.shape = SurfaceShape::CylinderSide;
  s.origin = a;
  s.length = (b - a).norm();
  s.axis = (b - a) / s.length;
  s.radius = radius;
  frameAround(s.axis, s.e1, s.e2);
  s.nu = cellsAlong(kTwoPi * radius, cell, 12);
  s.nv = cellsAlong(s.length, cell);
  for (int j = 0; j <= s.nv; ++j)
    for (int i = 0; i <= s.nu; ++i) {
      const double theta = kTwoPi * i / s.nu;
      const Eigen::Vector3d radial = std::cos(theta) * s.e1 + std::sin(theta) * s.e2;
      s.vertices.push_back(a + (s.length * j / s.nv) * s.axis + radius * radial);
      s.normals.push_back(radial);
    }
  gridTriangles(s);
  zeroFields(s);
  return s;
}

Surface discSurface(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius, double cell) {
  Surface s;
  s.shape = SurfaceShape::Disc;
  s.origin = centre;
  s.axis = normal;
  s.radius = radius;
  frameAround(normal, s.e1, s.e2);
  s.nu = cellsAlong(radius, cell);
  s.nv = cellsAlong(kTwoPi * radius, cell, 12);
  for (int j = 0; j <= s.nv; ++j)
    for (int i = 0; i <= s.nu; ++i) {
      const double theta = kTwoPi * j / s.nv;
      s.vertices.push_back(centre + (radius * i / s.nu) * (std::cos(theta) * s.e1 + std::sin(theta) * s.e2));
      s.normals.push_back(normal);
    }
  gridTriangles(s);
  zeroFields(s);
  return s;
}

Surface meshSurface(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles) {
  Surface s;
  s.shape = SurfaceShape::Mesh;
  s.vertices = vertices;
  s.normals.assign(vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : triangles) {
    s.triangles.push_back({t[0], t[1], t[2]});
    const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d n = (vertices[static_cast<std::size_t>(t[1])] - a).cross(vertices[static_cast<std::size_t>(t[2])] - a);
    for (int k : t) s.normals[static_cast<std::size_t>(k)] += n;  // area-weighted
  }
  for (Eigen::Vector3d& n : s.normals)
    if (n.norm() > 0) n.normalize();
  s.visible.assign(s.triangles.size(), 1);
  zeroFields(s);
  return s;
}

}  // namespace thermomap::drivers::sim

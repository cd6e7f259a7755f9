#pragma once
// One surface of a primitive with its vertex mesh and the fields that live on it. Grid surfaces
// (a parallelogram, a triangle, a cylinder's side, a disc) place vertex (i, j), i in [0, nu],
// j in [0, nv], at index i + j*(nu+1), and split cell (i, j) along one diagonal into triangles
// 2*(i + j*nu) (v00 v10 v01) and 2*(i + j*nu) + 1 (v10 v11 v01); a mesh surface keeps its own.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products, inverses
#include <array>
#include <cstdint>
#include <vector>

namespace thermomap::drivers::sim {

enum class SurfaceShape { Parallelogram, Triangle, CylinderSide, Disc, Mesh };

struct Surface {
  SurfaceShape shape = SurfaceShape::Parallelogram;
  int primitive = 0;
  int material = 0;
  // Parallelogram/Triangle: origin + a*edgeU + b*edgeV (a, b in [0, 1]; a + b <= 1 on a
  // triangle), normal fixed. CylinderSide: origin = axis start, axis unit, length, radius, e1/e2
  // the angle's reference directions. Disc: origin = centre, axis = normal, radius, e1/e2.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), edgeU = Eigen::Vector3d::UnitX(), edgeV = Eigen::Vector3d::UnitY();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(), e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();
  double length = 0, radius = 0;
  int nu = 1, nv = 1;
  Eigen::Vector3d dualU = Eigen::Vector3d::Zero(), dualV = Eigen::Vector3d::Zero();  // plane coordinates

  std::vector<Eigen::Vector3d> vertices, normals;
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<std::uint8_t> visible;  // per triangle: part of the truth mesh (scene.ply)
  std::vector<float> temperature;     // degrees C per vertex
  std::vector<float> sunlight;        // direct sun irradiance at the vertex now, W/m^2

  bool grid() const { return shape != SurfaceShape::Mesh; }
  // Fractional grid coordinates (in [0, nu] x [0, nv]) of a point on a grid surface.
  Eigen::Vector2d gridCoords(const Eigen::Vector3d& p) const;
  // The triangle holding a point of a grid surface and its barycentric weights.
  void locate(const Eigen::Vector3d& p, int& triangle, Eigen::Vector3d& weights) const;
  double interpolate(const std::vector<float>& field, int triangle, const Eigen::Vector3d& weights) const;
};

// Grid surfaces, each with its vertices, normals, triangles and zeroed fields.
Surface parallelogramSurface(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& normal, double cell, bool triangle = false);
Surface cylinderSideSurface(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, double cell);
Surface discSurface(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double radius, double cell);
// A mesh's own triangles with area-weighted vertex normals.
Surface meshSurface(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles);

}  // namespace thermomap::drivers::sim

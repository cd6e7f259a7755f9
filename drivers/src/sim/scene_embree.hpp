#pragma once
// Embree's view of a scene: one geometry per primitive (triangles for planar faces and meshes,
// a user geometry with closed-form intersection for cylinders). Embree traverses in single
// precision; every hit is then recomputed in double against the primitive's own shape, so
// distances are exact to rounding however far the ray went.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "drivers/sim/primitives.hpp"

namespace thermomap::drivers::sim {

// The nearest intersection of a ray with one primitive: distance and which of the primitive's
// surfaces (its index among surfacesOf(primitive)) and, for a mesh, which triangle.
struct PrimitiveHit {
  int primitive = -1;
  int part = 0;
  int triangle = -1;
  double t = 0;
};

class EmbreeScene {
 public:
  explicit EmbreeScene(const std::vector<Primitive>& primitives);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Rays ignore hits closer than tNear (a ray leaving a surface must not meet it again).
  PrimitiveHit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tNear, double tMax) const;
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tNear, double tMax) const;
  // Up to 16 coherent rays from one origin (a camera's neighbouring pixels) as one packet.
  void intersect16(const Eigen::Vector3d& origin, const Eigen::Vector3d* dirs, int count, double tNear, double tMax,
                   PrimitiveHit* out) const;

 private:
  struct Handles;
  // Embree's hit (geometry, triangle, single-precision t) recomputed in double.
  PrimitiveHit resolve(unsigned geomID, unsigned primID, float tFar, const Eigen::Vector3d& origin,
                       const Eigen::Vector3d& dir, double tNear, double tMax) const;
  std::unique_ptr<Handles> handles_;
};

// Closed-form nearest hit of a ray with a cylinder (side, then caps as parts 1 and 2) in
// (tNear, tMax); t < 0 when missed.
PrimitiveHit intersectCylinder(const Cylinder& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tNear,
                               double tMax);

}  // namespace thermomap::drivers::sim

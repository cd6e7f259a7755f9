#pragma once
// The surfaces each primitive is drawn with, in a fixed order: a box's six faces as
// axis*2 + (outward along +axis) of its own axes, a cylinder's side then its caps at a and b,
// a prism's ends then its three sides.
#include <vector>

#include "drivers/sim/primitives.hpp"
#include "drivers/sim/surface.hpp"

namespace thermomap::drivers::sim {

std::vector<Surface> surfacesOf(const Primitive& primitive);

// The parallelograms and triangles bounding a prism, as (origin, u, v, outward normal, triangle?).
struct PlanarFace {
  Eigen::Vector3d origin, u, v, normal;
  bool triangle = false;
};
std::vector<PlanarFace> planarFaces(const Primitive& primitive);  // boxes, planes and prisms

}  // namespace thermomap::drivers::sim

#pragma once
// The simulator's building blocks, in the scene frame S (metres, z up), each with a material,
// the edge length of its surface's vertex grid and an optional planted temperature excess.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products, inverses
#include <Eigen/Geometry>  // cross products and turns, in every file that places primitives
#include <array>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace thermomap::drivers::sim {

enum class Texture { Concrete, Paving, Grass, Glass, Foliage, Bark, Metal, Asphalt };

struct Material {
  std::string name;
  Texture texture = Texture::Concrete;
  Eigen::Vector3d albedo{0.5, 0.5, 0.5};  // mean visible reflectance, linear RGB
  double emissivity = 0.95;               // long-wave; glass and bare metal lower than concrete
  double solarGain = 12.0;                // K of surface warming per kW/m^2 absorbed sunlight
  double lagHours = 2.0;                  // thermal inertia: time constant of the response
  bool glass = false;                     // no LiDAR return at grazing incidence
  double lidarReflectivity = 1.0;         // share of LiDAR returns kept at normal incidence (wet, black: less)
};

struct PrimitiveBase {
  int material = 0;
  double cell = 0.1;    // vertex grid edge length on its surfaces, metres
  double hotDelta = 0;  // K added to every vertex (a planted hot spot), 0 otherwise
};

// Extent lo..hi, turned by yawDeg about the vertical axis through its centre.
struct Box : PrimitiveBase {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Ones();
  double yawDeg = 0;
};
inline Box makeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int material, double cell = 0.1,
                   double hotDelta = 0, double yawDeg = 0) {
  Box b;
  b.lo = lo;
  b.hi = hi;
  b.material = material;
  b.cell = cell;
  b.hotDelta = hotDelta;
  b.yawDeg = yawDeg;
  return b;
}

// Axis a -> b. A pipe may carry a fluid whose temperature runs linearly from a to b; its
// surface then sits `coupling` of the way from the weather-driven temperature to the fluid's
// (1: bare metal, a few hundredths: insulated).
struct Cylinder : PrimitiveBase {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::UnitZ();
  double radius = 0.1;
  bool caps = true;
  std::optional<std::array<double, 2>> fluidTemperature;  // degrees C at a and at b
  double coupling = 1.0;
};

// A parallelogram origin + s*u + t*v, s, t in [0, 1], seen from both sides (a sloped roof, a
// platform). Its normal u x v is flipped to face up (or kept, for a vertical one).
struct Plane : PrimitiveBase {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();
};

// A triangle extruded along a vector (a gable roof, a ramp): two triangular ends and three
// parallelogram sides.
struct Prism : PrimitiveBase {
  std::array<Eigen::Vector3d, 3> profile{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()};
  Eigen::Vector3d extrusion = Eigen::Vector3d::UnitY();
};

// Triangles in the scene frame (already placed), counter-clockwise seen from outside.
struct Mesh : PrimitiveBase {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

using Primitive = std::variant<Box, Cylinder, Plane, Prism, Mesh>;

inline const PrimitiveBase& baseOf(const Primitive& p) {
  return std::visit([](const auto& s) -> const PrimitiveBase& { return s; }, p);
}
inline PrimitiveBase& baseOf(Primitive& p) {
  return std::visit([](auto& s) -> PrimitiveBase& { return s; }, p);
}

// A (turned) box's unit axes as columns, and its centre.
Eigen::Matrix3d boxAxes(const Box& box);
inline Eigen::Vector3d boxCentre(const Box& box) { return 0.5 * (box.lo + box.hi); }

// Closed-form distance from p to the primitive's surface, and whether p lies inside a solid one.
double distanceTo(const Primitive& primitive, const Eigen::Vector3d& p);
bool inside(const Primitive& primitive, const Eigen::Vector3d& p, double margin);
// Axis-aligned bounds.
void boundsOf(const Primitive& primitive, Eigen::Vector3d& lo, Eigen::Vector3d& hi);

}  // namespace thermomap::drivers::sim

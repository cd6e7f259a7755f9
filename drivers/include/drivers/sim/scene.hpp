#pragma once
// A simulated scene in its own frame S (x east, y north, z up, metres): boxes (with a yaw),
// cylinders of any axis, planar parallelograms, prisms and triangle meshes, with materials, ray
// cast through Embree (hits refined in double precision against the primitive's closed form).
// Every primitive's surface carries a vertex mesh (a regular grid on boxes, planes, prisms and
// cylinders, the file's own vertices on meshes); the surface temperature and sunlight are
// vertex values interpolated linearly across each triangle, so scene.ply, the thermal images
// and the truth all read the same field.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/primitives.hpp"
#include "drivers/sim/surface.hpp"

namespace thermomap::drivers::sim {

struct PrimitiveHit;  // Embree's answer, before the surface lookup

struct Hit {
  double t = 0;        // ray parameter (distance for unit directions)
  int primitive = -1;  // index into Scene::primitives()
  int surface = -1;    // index into Scene::surfaces()
  int triangle = -1;   // index into that surface's triangles
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();  // barycentric weights of its vertices
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, facing the ray
  bool valid() const { return primitive >= 0; }
};

// What a point of the surface looks like now.
struct SurfaceSample {
  double temperature = 0;  // degrees C (true surface temperature)
  double sunlight = 0;     // W/m^2 direct
  Eigen::Vector3d albedo;  // textured
  const Material* material = nullptr;
};

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  int addMaterial(Material m);
  // Each returns the primitive's index; throws InputError on an empty or degenerate shape.
  int addBox(const Box& box);
  int addCylinder(const Cylinder& cylinder);
  int addPlane(const Plane& plane);
  int addPrism(const Prism& prism);
  int addMesh(Mesh mesh);
  // Builds the surfaces and the Embree scene; call once all primitives are in.
  void finalize();

  Hit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const;
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const;
  // The same for up to 16 unit rays from one origin (neighbouring camera pixels), traced as one
  // packet: the hits equal intersect()'s.
  void intersect16(const Eigen::Vector3d& origin, const Eigen::Vector3d* dirs, int count, double tMax, Hit* out) const;
  // Unsigned distance from p to the nearest primitive surface, in closed form (an independent
  // check of ray casting).
  double distanceToSurface(const Eigen::Vector3d& p) const;
  // Whether p lies inside a solid primitive (box or cylinder) other than `except`.
  bool insideSolid(const Eigen::Vector3d& p, int except = -1) const;

  SurfaceSample sample(const Hit& hit) const;
  double interpolate(const Hit& hit, const std::vector<float>& field) const;
  Eigen::Vector3d albedoAt(const Hit& hit) const;
  const Material& materialOf(const Hit& hit) const;

  const std::vector<Primitive>& primitives() const { return primitives_; }
  const std::vector<Material>& materials() const { return materials_; }
  std::vector<Surface>& surfaces() { return surfaces_; }
  const std::vector<Surface>& surfaces() const { return surfaces_; }
  Primitive& primitive(int i) { return primitives_[static_cast<std::size_t>(i)]; }

  // Thin features drawn into the albedo texture (cracks): segments on a surface.
  struct Crack {
    Eigen::Vector3d a, b;
    double halfWidth = 0.004;
  };
  std::vector<Crack> cracks;
  // Surface damp stains drawn darker in the texture: centre and radius.
  struct Stain {
    Eigen::Vector3d centre;
    double radius = 0.5;
  };
  std::vector<Stain> stains;

 private:
  struct Embree;
  Hit complete(const PrimitiveHit& p, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const;
  std::vector<Material> materials_;
  std::vector<Primitive> primitives_;
  std::vector<Surface> surfaces_;
  std::vector<std::array<Eigen::Vector3d, 2>> bounds_;  // per primitive, for insideSolid's early out
  std::unique_ptr<Embree> embree_;
};

}  // namespace thermomap::drivers::sim

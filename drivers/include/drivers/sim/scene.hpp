#pragma once
// A simulated scene in its own frame S (x east, y north, z up, metres): axis-aligned boxes with
// materials, ray cast analytically through a BVH. Every box face carries a regular vertex grid
// (cells split along one diagonal into two triangles); the surface temperature and sunlight are
// vertex values interpolated linearly across each triangle, so scene.ply, the thermal images and
// the truth all read the same field.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace thermomap::drivers::sim {

enum class Texture { Concrete, Paving, Grass, Glass, Foliage, Bark, Metal, Asphalt };

struct Material {
  std::string name;
  Texture texture = Texture::Concrete;
  Eigen::Vector3d albedo{0.5, 0.5, 0.5};  // mean visible reflectance, linear RGB
  double emissivity = 0.95;               // long-wave; glass lower than concrete
  double solarGain = 12.0;                // K of surface warming per kW/m^2 absorbed sunlight
  double lagHours = 2.0;                  // thermal inertia: time constant of the response
  bool glass = false;                     // no LiDAR return at grazing incidence
};

// A vertex grid on one face of a box: vertex (i, j) sits at origin + i*du*U + j*dv*V.
struct FaceGrid {
  int box = 0;
  int axis = 0;   // normal axis 0,1,2
  int sign = 1;   // normal points to +axis or -axis
  int uAxis = 1, vAxis = 2;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double du = 1, dv = 1;
  double invDu = 1, invDv = 1;
  int nu = 1, nv = 1;                // cells
  std::vector<float> temperature;   // degrees C, (nu+1)*(nv+1), index i + j*(nu+1)
  std::vector<float> sunlight;      // direct sun irradiance at the vertex now, W/m^2
  Eigen::Vector3d normal() const;
};

struct Box {
  Eigen::Vector3d lo, hi;
  int material = 0;
  double cell = 0.1;      // grid edge length on its faces, metres
  double hotDelta = 0;    // K added to every vertex (planted hot spot), 0 otherwise
};

struct Hit {
  double t = 0;  // ray parameter (distance for unit directions)
  int box = -1;
  int face = -1;  // index into Scene::faces()
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  bool valid() const { return box >= 0; }
};

// What a point of the surface looks like now.
struct SurfaceSample {
  double temperature = 0;        // degrees C (true surface temperature)
  double sunlight = 0;           // W/m^2 direct
  Eigen::Vector3d albedo;        // textured
  const Material* material = nullptr;
};

class Scene {
 public:
  int addMaterial(Material m);
  int addBox(const Box& box);
  // Builds the face grids and the BVH; call once all boxes are in.
  void finalize();

  Hit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const;
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const;
  // Unsigned distance from p to the nearest box surface (an independent check of ray casting).
  double distanceToSurface(const Eigen::Vector3d& p) const;
  SurfaceSample sample(const Hit& hit) const;
  // Face-grid interpolation of a vertex field at a surface point of that face.
  double interpolate(const FaceGrid& f, const std::vector<float>& field, const Eigen::Vector3d& p) const;
  Eigen::Vector3d albedoAt(const Hit& hit) const;

  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<Material>& materials() const { return materials_; }
  std::vector<FaceGrid>& faces() { return faces_; }
  const std::vector<FaceGrid>& faces() const { return faces_; }
  // Boxes whose bounding sphere reaches inside a cone (apex, unit axis, half angle), nearest
  // first, each with its distance from the apex (a lower bound on any hit along the cone): the
  // cameras test only these per image tile and stop once the bound passes the nearest hit.
  struct Candidate {
    double bound;
    int box;
  };
  void coneCandidates(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double halfAngle,
                      std::vector<Candidate>& out) const;
  // Nearest hit among candidates, for a unit `dir` from the cone's apex.
  Hit intersectBoxes(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax,
                     const std::vector<Candidate>& candidates) const;

  // Thin features drawn into the albedo texture (cracks): segments on a face plane.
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
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int first = 0, count = 0;   // leaf range in order_
  };
  int build(int first, int count);
  Hit finishHit(double t, int box, int axis, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;

  std::vector<Material> materials_;
  std::vector<Box> boxes_;
  std::vector<FaceGrid> faces_;  // 6 per box, index box*6 + axis*2 + (sign > 0)
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Eigen::Vector4d> spheres_;  // bounding sphere per box: centre, radius
};

}  // namespace thermomap::drivers::sim

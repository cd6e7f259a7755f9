#include "drivers/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "sim/primitive_surfaces.hpp"
#include "sim/scene_embree.hpp"
#include "sim/texture.hpp"

namespace thermomap::drivers::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNear = 1e-7;  // rays leaving a surface ignore hits closer than this

void requireMaterial(const PrimitiveBase& base, std::size_t materials, const char* what) {
  if (base.material < 0 || base.material >= static_cast<int>(materials))
    throw InputError(std::string("scene: ") + what + " material index out of range");
  if (!(base.cell > 0)) throw InputError(std::string("scene: ") + what + " cell must be positive");
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

struct Scene::Embree {
  explicit Embree(const std::vector<Primitive>& p) : scene(p) {}
  EmbreeScene scene;
  std::vector<int> firstSurface;  // per primitive
};

Scene::Scene() = default;
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

int Scene::addMaterial(Material m) {
  materials_.push_back(std::move(m));
  return static_cast<int>(materials_.size()) - 1;
}

int Scene::addBox(const Box& box) {
  if (!(box.hi.array() > box.lo.array()).all()) throw InputError("scene: box with empty extent");
  if (!std::isfinite(box.yawDeg)) throw InputError("scene: box yaw must be finite");
  requireMaterial(box, materials_.size(), "box");
  primitives_.emplace_back(box);
  return static_cast<int>(primitives_.size()) - 1;
}

int Scene::addCylinder(const Cylinder& c) {
  if (!finite(c.a) || !finite(c.b) || (c.b - c.a).norm() < 1e-6) throw InputError("scene: cylinder with no length");
  if (!(c.radius > 0)) throw InputError("scene: cylinder radius must be positive");
  if (!(c.coupling >= 0 && c.coupling <= 1)) throw InputError("scene: cylinder coupling must be in [0, 1]");
  requireMaterial(c, materials_.size(), "cylinder");
  primitives_.emplace_back(c);
  return static_cast<int>(primitives_.size()) - 1;
}

int Scene::addPlane(const Plane& p) {
  if (!finite(p.origin) || p.u.cross(p.v).norm() < 1e-9) throw InputError("scene: plane with no area");
  requireMaterial(p, materials_.size(), "plane");
  primitives_.emplace_back(p);
  return static_cast<int>(primitives_.size()) - 1;
}

int Scene::addPrism(const Prism& p) {
  const Eigen::Vector3d n = (p.profile[1] - p.profile[0]).cross(p.profile[2] - p.profile[0]);
  if (n.norm() < 1e-9) throw InputError("scene: prism profile with no area");
  if (std::abs(n.normalized().dot(p.extrusion)) < 1e-6) throw InputError("scene: prism extrusion lies in its profile's plane");
  requireMaterial(p, materials_.size(), "prism");
  primitives_.emplace_back(p);
  return static_cast<int>(primitives_.size()) - 1;
}

int Scene::addMesh(Mesh mesh) {
  if (mesh.triangles.empty()) throw InputError("scene: mesh '" + mesh.name + "' has no triangles");
  for (const auto& t : mesh.triangles)
    for (int k : t)
      if (k < 0 || k >= static_cast<int>(mesh.vertices.size()))
        throw InputError("scene: mesh '" + mesh.name + "' has a vertex index out of range");
  for (const Eigen::Vector3d& v : mesh.vertices)
    if (!finite(v)) throw InputError("scene: mesh '" + mesh.name + "' has a vertex that is not finite");
  requireMaterial(mesh, materials_.size(), "mesh");
  primitives_.emplace_back(std::move(mesh));
  return static_cast<int>(primitives_.size()) - 1;
}

void Scene::finalize() {
  surfaces_.clear();
  bounds_.clear();
  for (const Primitive& p : primitives_) {
    std::array<Eigen::Vector3d, 2> b;
    boundsOf(p, b[0], b[1]);
    bounds_.push_back(b);
  }
  embree_ = std::make_unique<Embree>(primitives_);
  for (std::size_t p = 0; p < primitives_.size(); ++p) {
    embree_->firstSurface.push_back(static_cast<int>(surfaces_.size()));
    for (Surface& s : surfacesOf(primitives_[p])) {
      s.primitive = static_cast<int>(p);
      s.material = baseOf(primitives_[p]).material;
      surfaces_.push_back(std::move(s));
    }
  }
  // A triangle whose centre lies inside another solid (the far asphalt's top a centimetre under
  // the paving) is never seen and must not be the truth nearest to a voxel.
  for (Surface& s : surfaces_)
    for (std::size_t k = 0; k < s.triangles.size(); ++k) {
      if (!s.visible[k]) continue;
      const auto& t = s.triangles[k];
      const Eigen::Vector3d c = (s.vertices[static_cast<std::size_t>(t[0])] + s.vertices[static_cast<std::size_t>(t[1])] +
                                 s.vertices[static_cast<std::size_t>(t[2])]) / 3;
      if (insideSolid(c, s.primitive)) s.visible[k] = 0;
    }
}

Hit Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const {
  if (!embree_) return {};
  return complete(embree_->scene.intersect(origin, dir, kNear, tMax), origin, dir, tMax);
}

void Scene::intersect16(const Eigen::Vector3d& origin, const Eigen::Vector3d* dirs, int count, double tMax, Hit* out) const {
  if (!embree_) {
    std::fill(out, out + count, Hit{});
    return;
  }
  PrimitiveHit hits[16];
  embree_->scene.intersect16(origin, dirs, count, kNear, tMax, hits);
  for (int k = 0; k < count; ++k) out[k] = complete(hits[k], origin, dirs[k], tMax);
}

Hit Scene::complete(const PrimitiveHit& p, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const {
  Hit h;
  if (p.primitive < 0 || !(p.t < tMax)) return h;
  h.t = p.t;
  h.primitive = p.primitive;
  h.surface = embree_->firstSurface[static_cast<std::size_t>(p.primitive)] + p.part;
  h.point = origin + p.t * dir;
  const Surface& s = surfaces_[static_cast<std::size_t>(h.surface)];
  if (s.grid()) {
    s.locate(h.point, h.triangle, h.weights);
  } else {
    h.triangle = p.triangle;
    const auto& t = s.triangles[static_cast<std::size_t>(p.triangle)];
    const Eigen::Vector3d &a = s.vertices[static_cast<std::size_t>(t[0])], &b = s.vertices[static_cast<std::size_t>(t[1])],
                          &c = s.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area = n.squaredNorm();
    const double wb = (h.point - a).cross(c - a).dot(n) / area, wc = (b - a).cross(h.point - a).dot(n) / area;
    h.weights = {1 - wb - wc, wb, wc};
  }
  switch (s.shape) {
    case SurfaceShape::CylinderSide: {
      const Eigen::Vector3d d = h.point - s.origin;
      h.normal = (d - d.dot(s.axis) * s.axis).normalized();
      break;
    }
    case SurfaceShape::Mesh: {
      const auto& t = s.triangles[static_cast<std::size_t>(h.triangle)];
      const Eigen::Vector3d& a = s.vertices[static_cast<std::size_t>(t[0])];
      h.normal = (s.vertices[static_cast<std::size_t>(t[1])] - a).cross(s.vertices[static_cast<std::size_t>(t[2])] - a).normalized();
      break;
    }
    default: h.normal = s.axis;
  }
  if (h.normal.dot(dir) > 0) h.normal = -h.normal;
  return h;
}

bool Scene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMax) const {
  return embree_ && embree_->scene.occluded(origin, dir, kNear, tMax);
}

double Scene::distanceToSurface(const Eigen::Vector3d& p) const {
  double best = kInf;
  for (const Primitive& prim : primitives_) best = std::min(best, distanceTo(prim, p));
  return best;
}

bool Scene::insideSolid(const Eigen::Vector3d& p, int except) const {
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    if (static_cast<int>(i) == except) continue;
    if (i < bounds_.size() && ((p.array() < bounds_[i][0].array()).any() || (p.array() > bounds_[i][1].array()).any())) continue;
    if (inside(primitives_[i], p, 1e-4)) return true;
  }
  return false;
}

double Scene::interpolate(const Hit& hit, const std::vector<float>& field) const {
  return surfaces_[static_cast<std::size_t>(hit.surface)].interpolate(field, hit.triangle, hit.weights);
}

const Material& Scene::materialOf(const Hit& hit) const {
  return materials_[static_cast<std::size_t>(surfaces_[static_cast<std::size_t>(hit.surface)].material)];
}

Eigen::Vector3d Scene::albedoAt(const Hit& hit) const {
  int axis = 0;
  hit.normal.cwiseAbs().maxCoeff(&axis);  // the texture's plane: the one the surface faces most
  Eigen::Vector3d albedo = textureAlbedo(materialOf(hit), hit.point, axis);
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
  const Surface& s = surfaces_[static_cast<std::size_t>(hit.surface)];
  SurfaceSample out;
  out.temperature = s.interpolate(s.temperature, hit.triangle, hit.weights);
  out.sunlight = s.interpolate(s.sunlight, hit.triangle, hit.weights);
  out.albedo = albedoAt(hit);
  out.material = &materialOf(hit);
  return out;
}

}  // namespace thermomap::drivers::sim

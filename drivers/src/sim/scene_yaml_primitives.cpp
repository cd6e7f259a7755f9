// The scene YAML's primitive lists: boxes, cylinders, planes, prisms and meshes. Each entry is
// checked field by field before it reaches the scene, so an error names the field, not the shape.
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <vector>

#include "core/yaml_section.hpp"
#include "sim/mesh_file.hpp"
#include "sim/scene_yaml_fields.hpp"

namespace thermomap::drivers::sim {
namespace {

void readBoxes(Section& top, const SceneMaterials& materials, SceneSetup& setup) {
  for (Section& s : top.list("boxes")) {
    Box box;
    box.lo = readPoint(s, "min");
    box.hi = readPoint(s, "max");
    box.material = readMaterial(s, materials);
    box.yawDeg = readNumber(s, "yaw_deg", 0.0);
    box.cell = readPositive(s, "cell", box.cell);
    s.finish();
    if (!(box.hi.array() > box.lo.array()).all()) s.fail(s.field("max"), "must exceed min on every axis");
    setup.scene.addBox(box);
  }
}

// A pipe's fluid: [at a, at b] in degrees C, and how strongly the surface follows it.
void readFluid(Section& s, Cylinder& c) {
  if (s.has("fluid_temperature")) {
    const std::vector<double> t = s.readMatrix("fluid_temperature", 1, 2, {});
    if (!std::isfinite(t[0]) || !std::isfinite(t[1])) s.fail(s.field("fluid_temperature"), "must be finite");
    c.fluidTemperature = std::array<double, 2>{t[0], t[1]};
  }
  if (s.has("coupling") && !c.fluidTemperature) s.fail(s.field("coupling"), "needs fluid_temperature");
  c.coupling = readNumber(s, "coupling", c.coupling);
  if (!(c.coupling >= 0 && c.coupling <= 1)) s.fail(s.field("coupling"), "must be in [0, 1]");
}

void readCylinders(Section& top, const SceneMaterials& materials, SceneSetup& setup) {
  for (Section& s : top.list("cylinders")) {
    Cylinder c;
    c.a = readPoint(s, "a");
    c.b = readPoint(s, "b");
    c.radius = readPositive(s, "radius");
    c.material = readMaterial(s, materials);
    c.cell = readPositive(s, "cell", c.cell);
    s.read("caps", c.caps);
    readFluid(s, c);
    s.finish();
    if ((c.b - c.a).norm() < 1e-6) s.fail(s.field("b"), "must differ from a (a cylinder needs a length)");
    setup.scene.addCylinder(c);
  }
}

void readPlanes(Section& top, const SceneMaterials& materials, SceneSetup& setup) {
  for (Section& s : top.list("planes")) {
    Plane p;
    p.origin = readPoint(s, "origin");
    p.u = readPoint(s, "u");
    p.v = readPoint(s, "v");
    p.material = readMaterial(s, materials);
    p.cell = readPositive(s, "cell", p.cell);
    s.finish();
    if (p.u.cross(p.v).norm() < 1e-9) s.fail(s.field("v"), "must not be parallel to u (a plane needs an area)");
    setup.scene.addPlane(p);
  }
}

void readPrisms(Section& top, const SceneMaterials& materials, SceneSetup& setup) {
  for (Section& s : top.list("prisms")) {
    Prism p;
    if (!s.has("profile")) s.fail(s.field("profile"), "is required");
    std::vector<std::vector<double>> profile;
    s.read("profile", profile);
    if (profile.size() != 3) s.fail(s.field("profile"), "needs 3 points");
    for (std::size_t k = 0; k < 3; ++k) {
      if (profile[k].size() != 3) s.fail(s.field("profile"), "each point needs 3 numbers");
      p.profile[k] = {profile[k][0], profile[k][1], profile[k][2]};
      if (!p.profile[k].allFinite()) s.fail(s.field("profile"), "must be finite");
    }
    p.extrusion = readPoint(s, "extrusion");
    p.material = readMaterial(s, materials);
    p.cell = readPositive(s, "cell", p.cell);
    s.finish();
    const Eigen::Vector3d n = (p.profile[1] - p.profile[0]).cross(p.profile[2] - p.profile[0]);
    if (n.norm() < 1e-9) s.fail(s.field("profile"), "has no area (its points are on one line)");
    if (std::abs(n.normalized().dot(p.extrusion)) < 1e-6) s.fail(s.field("extrusion"), "lies in the profile's plane");
    setup.scene.addPrism(p);
  }
}

// Turned by roll about x, then pitch about y, then yaw about z (R = Rz Ry Rx), as a vehicle's attitude.
Eigen::Matrix3d rotationFromDegrees(const Eigen::Vector3d& rollPitchYaw) {
  const Eigen::Vector3d r = rollPitchYaw * (M_PI / 180.0);
  return (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The file's mesh scaled, turned and moved into the scene; triangles without area are dropped
// (a ray cannot meet them, and their normal is undefined).
Mesh placeMesh(const MeshData& data, double scale, const Eigen::Matrix3d& R, const Eigen::Vector3d& translation) {
  Mesh mesh;
  mesh.vertices.reserve(data.vertices.size());
  for (const Eigen::Vector3d& v : data.vertices) mesh.vertices.push_back(translation + R * (scale * v));
  for (const std::array<int, 3>& t : data.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    if ((b - a).cross(c - a).norm() > 1e-12) mesh.triangles.push_back(t);
  }
  return mesh;
}

void readMeshes(Section& top, const SceneMaterials& materials, SceneSetup& setup, const std::filesystem::path& folder) {
  for (Section& s : top.list("meshes")) {
    std::string file;
    s.read("file", file);
    if (file.empty()) s.fail(s.field("file"), "is required");
    const int material = readMaterial(s, materials);
    const Eigen::Vector3d translation = readPoint(s, "translation", Eigen::Vector3d::Zero());
    const Eigen::Vector3d rotation = readPoint(s, "rotation_deg", Eigen::Vector3d::Zero());
    const double scale = readPositive(s, "scale", 1.0);
    s.finish();
    const std::filesystem::path path = folder / file;  // an absolute file stays as it is
    MeshData data;
    try {
      data = readMeshFile(path);
    } catch (const InputError& e) {
      s.fail(s.field("file"), e.what());
    }
    Mesh mesh = placeMesh(data, scale, rotationFromDegrees(rotation), translation);
    for (const Eigen::Vector3d& v : mesh.vertices)
      if (!v.allFinite()) s.fail(s.field("scale"), "places a vertex of '" + path.string() + "' beyond finite numbers");
    if (mesh.triangles.empty()) s.fail(s.field("file"), "'" + path.string() + "': no triangle has an area");
    mesh.name = path.string();
    mesh.material = material;
    setup.scene.addMesh(std::move(mesh));
  }
}

}  // namespace

void readPrimitives(Section& top, const SceneMaterials& materials, SceneSetup& setup, const std::filesystem::path& folder) {
  readBoxes(top, materials, setup);
  readCylinders(top, materials, setup);
  readPlanes(top, materials, setup);
  readPrisms(top, materials, setup);
  readMeshes(top, materials, setup, folder);
}

}  // namespace thermomap::drivers::sim

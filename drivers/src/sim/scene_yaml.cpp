#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "drivers/sim/scenes.hpp"
#include "sim/scene_builder.hpp"
#include "core/yaml_section.hpp"

namespace thermomap::drivers::sim {
namespace {

Texture textureFromName(Section& s, const std::string& name) {
  static const std::map<std::string, Texture> names = {
      {"concrete", Texture::Concrete}, {"paving", Texture::Paving}, {"grass", Texture::Grass},
      {"glass", Texture::Glass},       {"foliage", Texture::Foliage}, {"bark", Texture::Bark},
      {"metal", Texture::Metal},       {"asphalt", Texture::Asphalt}};
  const auto it = names.find(name);
  if (it == names.end()) s.fail(s.field("texture"), "unknown texture '" + name + "'");
  return it->second;
}

void requireBox(Section& s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  if (!(hi.array() > lo.array()).all()) s.fail(s.field("max"), "must exceed min on every axis");
}

Eigen::Vector3d axisNormal(Section& s, const Eigen::Vector3d& n) {
  if (std::abs(n.norm() - 1) > 1e-9 || n.cwiseAbs().maxCoeff() < 1 - 1e-9)
    s.fail(s.field("normal"), "must be an axis direction such as [0, -1, 0]");
  return n;
}

using Materials = std::map<std::string, int>;  // scene material index by name

Materials readMaterials(Section& top, SceneSetup& setup) {
  Materials materials;
  for (Section& m : top.list("materials")) {
    Material mat;
    std::string texture = "concrete";
    m.read("name", mat.name);
    m.read("texture", texture);
    mat.texture = textureFromName(m, texture);
    mat.albedo = m.readVector3("albedo", mat.albedo);
    m.read("emissivity", mat.emissivity);
    m.read("solar_gain", mat.solarGain);
    m.read("lag_hours", mat.lagHours);
    m.read("glass", mat.glass);
    m.finish();
    if (mat.name.empty()) m.fail(m.field("name"), "is required");
    if (!(mat.emissivity > 0 && mat.emissivity <= 1)) m.fail(m.field("emissivity"), "must be in (0, 1]");
    if (!(mat.lagHours > 0)) m.fail(m.field("lag_hours"), "must be positive");
    if (!(mat.albedo.array() >= 0).all() || !(mat.albedo.array() <= 1).all()) m.fail(m.field("albedo"), "must be in [0, 1]");
    materials[mat.name] = setup.scene.addMaterial(mat);
  }
  return materials;
}

int materialOf(Section& s, const Materials& materials) {
  std::string name;
  s.read("material", name);
  const auto it = materials.find(name);
  if (it == materials.end()) s.fail(s.field("material"), "unknown material '" + name + "'");
  return it->second;
}

void readBoxes(Section& top, const Materials& materials, SceneSetup& setup) {
  for (Section& b : top.list("boxes")) {
    Box box;
    box.lo = b.readVector3("min", Eigen::Vector3d::Zero());
    box.hi = b.readVector3("max", Eigen::Vector3d::Zero());
    box.material = materialOf(b, materials);
    b.read("cell", box.cell);
    b.finish();
    requireBox(b, box.lo, box.hi);
    if (!(box.cell > 0)) b.fail(b.field("cell"), "must be positive");
    setup.scene.addBox(box);
  }
}

// The kind-specific fields of an anomaly, after its kind, label and delta. Each returns the
// number of anomaly ids it takes.
int readHotSpot(Section& a, const Materials& materials, SceneSetup& setup, int id, const std::string& label, double delta) {
  const Eigen::Vector3d lo = a.readVector3("min", Eigen::Vector3d::Zero()), hi = a.readVector3("max", Eigen::Vector3d::Zero());
  const int m = materialOf(a, materials);
  a.finish();
  requireBox(a, lo, hi);
  hotBox(setup, id, label, lo, hi, m, delta);
  return 1;
}

int readColdDamp(Section& a, SceneSetup& setup, int id, double delta) {
  const Eigen::Vector3d centre = a.readVector3("centre", Eigen::Vector3d::Zero());
  const Eigen::Vector3d normal = axisNormal(a, a.readVector3("normal", Eigen::Vector3d::Zero()));
  double radius = 0.5;
  a.read("radius", radius);
  a.finish();
  if (!(radius > 0)) a.fail(a.field("radius"), "must be positive");
  dampZone(setup, id, centre, normal, radius, delta);
  return 1;
}

int readCrack(Section& a, SceneSetup& setup, int id, double delta) {  // one id per polyline segment
  std::vector<std::vector<double>> points;
  a.read("points", points);
  const Eigen::Vector3d normal = axisNormal(a, a.readVector3("normal", Eigen::Vector3d::Zero()));
  a.finish();
  std::vector<Eigen::Vector3d> polyline;
  for (const auto& p : points) {
    if (p.size() != 3) a.fail(a.field("points"), "each point needs 3 numbers");
    polyline.emplace_back(p[0], p[1], p[2]);
  }
  if (polyline.size() < 2) a.fail(a.field("points"), "needs at least 2 points");
  crack(setup, id, polyline, normal, delta);
  return static_cast<int>(polyline.size()) - 1;
}

void readAnomalies(Section& top, const Materials& materials, SceneSetup& setup) {
  int id = 1;
  for (Section& a : top.list("anomalies")) {
    std::string kind, label = "anomaly";
    double delta = 0;
    a.read("kind", kind);
    a.read("label", label);
    a.read("delta", delta);
    if (kind == "hot_spot") id += readHotSpot(a, materials, setup, id, label, delta);
    else if (kind == "cold_damp") id += readColdDamp(a, setup, id, delta);
    else if (kind == "crack") id += readCrack(a, setup, id, delta);
    else a.fail(a.field("kind"), "unknown kind '" + kind + "' (expected hot_spot, cold_damp or crack)");
  }
}

void readWalk(Section& w, WalkPlan& plan) {
  const std::vector<double> c = w.readMatrix("centre", 1, 2, {plan.centre.x(), plan.centre.y()});
  const std::vector<double> axes = w.readMatrix("semi_axes", 1, 2, {plan.semiX, plan.semiY});
  plan.centre = {c[0], c[1]};
  plan.semiX = axes[0];
  plan.semiY = axes[1];
  w.read("height", plan.height);
  w.read("speed", plan.speed);
  plan.lookAt = w.readVector3("look_at", plan.lookAt);
  double phaseDeg = plan.phase * 180 / M_PI;
  w.read("phase_deg", phaseDeg);
  plan.phase = phaseDeg * M_PI / 180;
  w.finish();
  if (!(plan.semiX > 0 && plan.semiY > 0)) w.fail(w.field("semi_axes"), "must be positive");
  if (!(plan.speed > 0)) w.fail(w.field("speed"), "must be positive");
}

}  // namespace

SceneSetup parseSceneYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root || !root.IsMap()) throw InputError(source + ": a scene must be a mapping");
  Section top(root, "", source);
  SceneSetup setup;
  setup.name = source;
  top.read("name", setup.name);
  const Materials materials = readMaterials(top, setup);
  readBoxes(top, materials, setup);
  readAnomalies(top, materials, setup);
  if (top.has("walk")) {
    Section w = top.child("walk");
    readWalk(w, setup.walk);
  }
  top.finish();
  if (setup.scene.boxes().empty()) top.fail("boxes", "a scene needs at least one box");
  setup.scene.finalize();
  return setup;
}

SceneSetup readSceneYaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseSceneYaml(ss.str(), path);
}

}  // namespace thermomap::drivers::sim

// The scene YAML: materials, the primitive lists (scene_yaml_primitives.cpp), planted anomalies
// and the walk, read strictly (core/yaml_section.hpp) so that every error names its field.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/yaml_section.hpp"
#include "drivers/sim/scenes.hpp"
#include "sim/scene_builder.hpp"
#include "sim/scene_yaml_fields.hpp"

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

SceneMaterials readMaterials(Section& top, SceneSetup& setup) {
  SceneMaterials materials;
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

// How far from its plane a disc or crack reaches (more than a wall's 3 cm on a curved surface).
double readDepth(Section& a) { return readPositive(a, "depth", 0.03); }

// The kind-specific fields of an anomaly, after its kind, label and delta. Each returns the
// number of anomaly ids it takes.
int readHotSpot(Section& a, const SceneMaterials& materials, SceneSetup& setup, int id, const std::string& label,
                double delta) {
  const bool box = a.has("min") || a.has("max") || a.has("material");
  const bool disc = a.has("centre") || a.has("normal") || a.has("radius") || a.has("depth");
  if (box == disc)
    a.fail(a.field("kind"), "a hot_spot is either a box (min, max, material) or a disc (centre, normal, radius, depth)");
  if (disc) {
    const Eigen::Vector3d centre = readPoint(a, "centre");
    const Eigen::Vector3d normal = readUnitVector(a, "normal");
    const double radius = readPositive(a, "radius");
    const double depth = readDepth(a);
    a.finish();
    hotSpot(setup, id, label, centre, normal, radius, delta, depth);
    return 1;
  }
  const Eigen::Vector3d lo = readPoint(a, "min"), hi = readPoint(a, "max");
  const int m = readMaterial(a, materials);
  a.finish();
  if (!(hi.array() > lo.array()).all()) a.fail(a.field("max"), "must exceed min on every axis");
  hotBox(setup, id, label, lo, hi, m, delta);
  return 1;
}

int readColdDamp(Section& a, SceneSetup& setup, int id, double delta) {
  const Eigen::Vector3d centre = readPoint(a, "centre", Eigen::Vector3d::Zero());
  const Eigen::Vector3d normal = readUnitVector(a, "normal");
  const double radius = readPositive(a, "radius", 0.5);
  const double depth = readDepth(a);
  a.finish();
  dampZone(setup, id, centre, normal, radius, delta, depth);
  return 1;
}

int readCrack(Section& a, SceneSetup& setup, int id, double delta) {  // one id per polyline segment
  std::vector<std::vector<double>> points;
  a.read("points", points);
  const Eigen::Vector3d normal = readUnitVector(a, "normal");
  const double depth = readDepth(a);
  a.finish();
  std::vector<Eigen::Vector3d> polyline;
  for (const auto& p : points) {
    if (p.size() != 3) a.fail(a.field("points"), "each point needs 3 numbers");
    polyline.emplace_back(p[0], p[1], p[2]);
    if (!polyline.back().allFinite()) a.fail(a.field("points"), "must be finite");
  }
  if (polyline.size() < 2) a.fail(a.field("points"), "needs at least 2 points");
  crack(setup, id, polyline, normal, delta, depth);
  return static_cast<int>(polyline.size()) - 1;
}

int readHotPipe(Section& a, SceneSetup& setup, int id, const std::string& label, double delta) {
  const Eigen::Vector3d from = readPoint(a, "a"), to = readPoint(a, "b");
  const double radius = readPositive(a, "radius");
  a.finish();
  if ((to - from).norm() < 1e-6) a.fail(a.field("b"), "must differ from a (a stretch of pipe needs a length)");
  hotPipe(setup, id, label, from, to, radius, delta);
  return 1;
}

void readAnomalies(Section& top, const SceneMaterials& materials, SceneSetup& setup) {
  int id = 1;
  for (Section& a : top.list("anomalies")) {
    std::string kind, label = "anomaly";
    a.read("kind", kind);
    a.read("label", label);
    const double delta = readNumber(a, "delta", 0.0);
    if (kind == "hot_spot") id += readHotSpot(a, materials, setup, id, label, delta);
    else if (kind == "cold_damp") id += readColdDamp(a, setup, id, delta);
    else if (kind == "crack") id += readCrack(a, setup, id, delta);
    else if (kind == "hot_pipe") id += readHotPipe(a, setup, id, label, delta);
    else a.fail(a.field("kind"), "unknown kind '" + kind + "' (expected hot_spot, cold_damp, crack or hot_pipe)");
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
  // The handheld loop: [{t, position, yaw_deg, pitch_deg, hold}], rules in route.hpp.
  for (Section& r : w.list("route")) {
    RouteWaypoint p;
    if (!r.has("t")) r.fail(r.field("t"), "is required");
    if (!r.has("position")) r.fail(r.field("position"), "is required");
    r.read("t", p.time);
    p.position = r.readVector3("position", p.position);
    r.read("yaw_deg", p.yawDeg);
    r.read("pitch_deg", p.pitchDeg);
    r.read("hold", p.hold);
    r.finish();
    plan.route.push_back(p);
  }
  w.finish();
  if (!(plan.semiX > 0 && plan.semiY > 0)) w.fail(w.field("semi_axes"), "must be positive");
  if (!(plan.speed > 0)) w.fail(w.field("speed"), "must be positive");
  if (w.has("route"))
    if (const auto problem = findRouteProblem(plan.route)) w.fail(w.field("route") + problem->where, problem->why);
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
  const SceneMaterials materials = readMaterials(top, setup);
  // Mesh files sit beside the scene file; a source that is no path leaves them relative to the
  // working directory.
  readPrimitives(top, materials, setup, std::filesystem::path(source).parent_path());
  readAnomalies(top, materials, setup);
  if (top.has("walk")) {
    Section w = top.child("walk");
    readWalk(w, setup.walk);
  }
  top.finish();
  if (setup.scene.primitives().empty()) top.fail("boxes", "a scene needs at least one primitive");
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

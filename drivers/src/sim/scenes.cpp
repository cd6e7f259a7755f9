#include "drivers/sim/scenes.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>

#include "core/error.hpp"
#include "drivers/sim/scene_registry.hpp"
#include "sim/generated_scenes.hpp"
#include "sim/scene_builder.hpp"

namespace thermomap::drivers::sim {

using Eigen::Vector3d;

const char* anomalyKindName(AnomalyKind kind) {
  switch (kind) {
    case AnomalyKind::HotSpot: return "hot_spot";
    case AnomalyKind::ColdDamp: return "cold_damp";
    case AnomalyKind::Crack: return "crack";
    case AnomalyKind::HotPipe: return "hot_pipe";
  }
  return "?";
}

bool isHot(AnomalyKind kind) { return kind == AnomalyKind::HotSpot || kind == AnomalyKind::HotPipe; }

const std::vector<std::string>& sceneNames() {
  static const std::vector<std::string> names = {"plaza", "hall", "plant"};
  return names;
}

Eigen::Matrix3d surfaceAxes(const Vector3d& normal) {
  Vector3d t1 = Vector3d::UnitZ().cross(normal);
  t1 = t1.norm() > 1e-6 ? t1.normalized() : Vector3d::UnitX();  // a horizontal surface
  Eigen::Matrix3d axes;
  axes << t1, normal.cross(t1), normal;
  return axes;
}

void hotBox(SceneSetup& setup, int id, const std::string& label, Vector3d lo, Vector3d hi, int material, double delta) {
  Anomaly a;
  a.id = id;
  a.kind = AnomalyKind::HotSpot;
  a.label = label;
  a.box = setup.scene.addBox(makeBox(lo, hi, material, 0.05, delta));
  a.centre = 0.5 * (lo + hi);
  a.extent = hi - lo;
  a.delta = delta;
  setup.anomalies.push_back(a);
}

void dampZone(SceneSetup& setup, int id, Vector3d centre, Vector3d normal, double radius, double delta, double depth) {
  Anomaly a;
  a.id = id;
  a.kind = AnomalyKind::ColdDamp;
  a.label = "seepage";
  a.centre = centre;
  a.normal = normal;
  a.radius = radius;
  a.axes = surfaceAxes(normal);
  a.extent = Vector3d(2 * radius, 2 * radius, 0);  // in the surface's plane
  a.delta = delta;
  a.depth = depth;
  setup.anomalies.push_back(a);
  setup.scene.stains.push_back({centre, radius});
}

void hotSpot(SceneSetup& setup, int id, const std::string& label, Vector3d centre, Vector3d normal, double radius,
             double delta, double depth) {
  Anomaly a;
  a.id = id;
  a.kind = AnomalyKind::HotSpot;
  a.label = label;
  a.centre = centre;
  a.normal = normal;
  a.radius = radius;
  a.axes = surfaceAxes(normal);
  a.extent = Vector3d(2 * radius, 2 * radius, 0);
  a.delta = delta;
  a.depth = depth;
  setup.anomalies.push_back(a);
}

void hotPipe(SceneSetup& setup, int id, const std::string& label, Vector3d a0, Vector3d b0, double radius, double delta) {
  Anomaly a;
  a.id = id;
  a.kind = AnomalyKind::HotPipe;
  a.label = label;
  a.a = a0;
  a.b = b0;
  a.centre = 0.5 * (a0 + b0);
  a.radius = radius;
  const Vector3d along = (b0 - a0).normalized();
  // The side the truth's temperature is read from: the top of a lying pipe, the south of a standing one.
  const Vector3d towards = std::abs(along.z()) < 0.7 ? Vector3d(0, 0, 1) : Vector3d(0, -1, 0);
  a.normal = (towards - towards.dot(along) * along).normalized();
  a.axes << along, a.normal.cross(along), a.normal;
  a.extent = Vector3d((b0 - a0).norm(), 2 * radius, 2 * radius);
  a.delta = delta;
  setup.anomalies.push_back(a);
}

void crack(SceneSetup& setup, int id, const std::vector<Vector3d>& polyline, Vector3d normal, double delta, double depth) {
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
    Anomaly a;
    a.id = id + static_cast<int>(i);
    a.kind = AnomalyKind::Crack;
    a.label = "facade crack";
    a.a = polyline[i];
    a.b = polyline[i + 1];
    a.centre = 0.5 * (a.a + a.b);
    a.normal = normal;
    a.radius = 0.08;  // the cooler band either side of the crack
    a.axes = surfaceAxes(normal);
    const Vector3d ab = a.b - a.a;
    a.extent = Vector3d(std::abs(ab.dot(a.axes.col(0))) + 0.016, std::abs(ab.dot(a.axes.col(1))) + 0.016, 0);
    a.delta = delta;
    a.depth = depth;
    setup.anomalies.push_back(a);
    setup.scene.cracks.push_back({a.a, a.b, 0.008});
  }
}

namespace {

struct Materials {
  int concrete, paving, asphalt, glass, foliage, bark, metal, wood;
};

Materials addMaterials(Scene& s) {
  Materials m{};
  m.concrete = s.addMaterial({"concrete", Texture::Concrete, {0.55, 0.54, 0.52}, 0.95, 36.0, 2.5, false});
  m.paving = s.addMaterial({"paving", Texture::Paving, {0.45, 0.40, 0.36}, 0.93, 40.0, 1.5, false});
  m.asphalt = s.addMaterial({"asphalt", Texture::Asphalt, {0.18, 0.18, 0.19}, 0.95, 35.0, 1.5, false});
  m.glass = s.addMaterial({"brown glass", Texture::Glass, {0.20, 0.13, 0.08}, 0.84, 14.0, 0.6, true});
  m.foliage = s.addMaterial({"foliage", Texture::Foliage, {0.12, 0.30, 0.10}, 0.97, 6.0, 0.3, false});
  m.bark = s.addMaterial({"bark", Texture::Bark, {0.30, 0.22, 0.15}, 0.95, 20.0, 1.0, false});
  m.metal = s.addMaterial({"painted metal", Texture::Metal, {0.60, 0.62, 0.65}, 0.90, 25.0, 0.5, false});
  m.wood = s.addMaterial({"wood", Texture::Bark, {0.45, 0.30, 0.18}, 0.92, 25.0, 0.8, false});
  return m;
}

void box(Scene& s, Vector3d lo, Vector3d hi, int material, double cell = 0.1, double hotDelta = 0) {
  s.addBox(makeBox(lo, hi, material, cell, hotDelta));
}

void tree(Scene& s, const Materials& m, double x, double y) {
  box(s, {x - 0.2, y - 0.2, 0}, {x + 0.2, y + 0.2, 3.2}, m.bark);
  box(s, {x - 1.8, y - 1.8, 3.0}, {x + 1.8, y + 1.8, 5.4}, m.foliage);
  box(s, {x - 1.2, y - 1.2, 5.4}, {x + 1.2, y + 1.2, 6.4}, m.foliage);
}

// Sports plaza: a concrete roof on pillars, open to the south, a back wall, paving, trees.
SceneSetup plaza() {
  SceneSetup s;
  s.name = "plaza";
  Scene& sc = s.scene;
  const Materials m = addMaterials(sc);
  box(sc, {-25, -15, -0.3}, {25, 15, 0}, m.paving);
  box(sc, {-100, -100, -0.31}, {100, 100, -0.01}, m.asphalt, 2.0);
  box(sc, {-15, 0, 5.0}, {15, 12.3, 5.4}, m.concrete);        // roof slab
  box(sc, {-15, 12.0, 0}, {15, 12.3, 5.0}, m.concrete);       // back wall
  for (double x : {-14.0, -5.0, 5.0, 14.0}) box(sc, {x - 0.25, 0.25, 0}, {x + 0.25, 0.75, 5.0}, m.concrete);
  for (double x : {-14.0, 14.0}) box(sc, {x - 0.25, 6.0, 0}, {x + 0.25, 6.5, 5.0}, m.concrete);
  box(sc, {-10, 8, 0}, {-8, 8.5, 0.45}, m.wood);  // benches
  box(sc, {8, 8, 0}, {10, 8.5, 0.45}, m.wood);
  tree(sc, m, -19, 3);
  tree(sc, m, 19, 3);
  tree(sc, m, 19, 9);
  tree(sc, m, -20, -8);
  hotBox(s, 1, "overheating electrical box", {3.0, 11.8, 1.2}, {3.6, 12.0, 2.0}, m.metal, 25.0);
  hotBox(s, 2, "hot water pipe", {-12.0, 11.85, 3.5}, {-4.0, 12.0, 3.65}, m.metal, 15.0);
  dampZone(s, 3, {-8.0, 12.0, 1.2}, {0, -1, 0}, 0.7, -4.0);
  dampZone(s, 4, {9.0, 12.0, 0.6}, {0, -1, 0}, 0.5, -2.5);
  crack(s, 5, {{6.0, 12.0, 0.5}, {6.6, 12.0, 1.4}, {6.4, 12.0, 2.5}}, {0, -1, 0}, -0.8);
  s.walk.centre = {0, -4};
  s.walk.semiX = 10;
  s.walk.semiY = 4;
  s.walk.lookAt = {0, 10, 2};
  s.walk.phase = -M_PI / 2;
  sc.finalize();
  return s;
}

// Campus hall: a concrete facade with windows and brown glass doors, cracks and stains, and
// far walls at 75-90 m so long range is exercised.
SceneSetup hall() {
  SceneSetup s;
  s.name = "hall";
  Scene& sc = s.scene;
  const Materials m = addMaterials(sc);
  box(sc, {-20, -15, -0.3}, {20, 10, 0}, m.paving);
  box(sc, {-110, -110, -0.31}, {110, 110, -0.01}, m.asphalt, 2.0);
  box(sc, {-10, 10, 0}, {10, 25, 10}, m.concrete);  // the hall
  const double windowZ[3] = {1.0, 4.2, 7.4};
  for (int floor = 0; floor < 3; ++floor)
    for (double x : {-8.0, -5.0, -2.0, 2.0, 5.0, 8.0}) {
      if (floor == 0 && (x == -2.0 || x == 2.0)) continue;  // the doors are there
      box(sc, {x - 0.9, 9.98, windowZ[floor]}, {x + 0.9, 10.0, windowZ[floor] + 1.6}, m.glass);
    }
  box(sc, {-1.5, 9.97, 0}, {1.5, 10.0, 2.6}, m.glass);  // brown glass doors
  box(sc, {-80, 90, 0}, {80, 93, 18}, m.concrete, 0.5);  // far walls
  box(sc, {75, -40, 0}, {78, 60, 15}, m.concrete, 0.5);
  tree(sc, m, -15, 3);
  tree(sc, m, 15, 3);
  hotBox(s, 1, "air-conditioner outlet", {6.0, 9.7, 0.8}, {6.8, 10.0, 1.6}, m.metal, 30.0);
  hotBox(s, 2, "hot riser pipe", {-9.2, 9.85, 0.0}, {-9.05, 10.0, 8.0}, m.metal, 12.0);
  dampZone(s, 3, {-6.5, 10.0, 0.6}, {0, -1, 0}, 0.6, -3.0);
  dampZone(s, 4, {3.5, 10.0, 6.6}, {0, -1, 0}, 0.5, -5.0);
  crack(s, 5, {{-3.6, 10.0, 3.2}, {-3.2, 10.0, 3.8}, {-3.5, 10.0, 4.5}}, {0, -1, 0}, -0.8);
  s.walk.centre = {0, 1};
  s.walk.semiX = 9;
  s.walk.semiY = 3;
  s.walk.lookAt = {0, 14, 4};
  s.walk.phase = -M_PI / 2;
  sc.finalize();
  return s;
}

}  // namespace

namespace {
std::map<std::string, std::function<SceneSetup()>>& registeredScenes() {
  static std::map<std::string, std::function<SceneSetup()>> scenes;
  return scenes;
}
}  // namespace

namespace {
// "random:SEED": SEED a whole number below 2^64, in decimal.
std::uint64_t parseRandomSeed(const std::string& name) {
  const std::string text = name.substr(7);
  std::uint64_t seed = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), seed);
  if (text.empty() || error != std::errc() || end != text.data() + text.size())
    throw InputError("--scene: '" + name + "': random:SEED needs a whole number 0 to 18446744073709551615 as SEED, not '" +
                     text + "'");
  return seed;
}
}  // namespace

void registerScene(const std::string& name, std::function<SceneSetup()> make) {
  if (name == "plaza" || name == "hall" || name == "plant" || name.starts_with("random:"))
    throw UsageError("registerScene: '" + name + "' is a built-in scene");
  registeredScenes()[name] = std::move(make);
}

SceneSetup buildScene(const std::string& name) {
  if (name == "plaza") return plaza();
  if (name == "hall") return hall();
  if (name == "plant") return plantScene();
  if (name.starts_with("random:")) return randomScene(parseRandomSeed(name));
  if (const auto it = registeredScenes().find(name); it != registeredScenes().end()) return it->second();
  if (name.size() > 5 && (name.ends_with(".yaml") || name.ends_with(".yml"))) return readSceneYaml(name);
  throw InputError("scene: unknown scene '" + name + "' (known: plaza, hall, plant, random:SEED, or a scene .yaml file)");
}

}  // namespace thermomap::drivers::sim

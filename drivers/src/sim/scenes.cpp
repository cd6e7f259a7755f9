#include "drivers/sim/scenes.hpp"

#include <map>

#include "core/error.hpp"
#include "drivers/sim/scene_registry.hpp"
#include "sim/scene_builder.hpp"

namespace thermomap::drivers::sim {

using Eigen::Vector3d;

const char* anomalyKindName(AnomalyKind kind) {
  switch (kind) {
    case AnomalyKind::HotSpot: return "hot_spot";
    case AnomalyKind::ColdDamp: return "cold_damp";
    case AnomalyKind::Crack: return "crack";
  }
  return "?";
}

const std::vector<std::string>& sceneNames() {
  static const std::vector<std::string> names = {"plaza", "hall"};
  return names;
}

void hotBox(SceneSetup& setup, int id, const std::string& label, Vector3d lo, Vector3d hi, int material, double delta) {
  Anomaly a;
  a.id = id;
  a.kind = AnomalyKind::HotSpot;
  a.label = label;
  a.box = setup.scene.addBox({lo, hi, material, 0.05, delta});
  a.centre = 0.5 * (lo + hi);
  a.extent = hi - lo;
  a.delta = delta;
  setup.anomalies.push_back(a);
}

// A damp disc on a wall plane whose normal is `normal` (an axis direction).
void dampZone(SceneSetup& setup, int id, Vector3d centre, Vector3d normal, double radius, double delta) {
  Anomaly a;
  a.id = id;
  a.kind = AnomalyKind::ColdDamp;
  a.label = "seepage";
  a.centre = centre;
  a.normal = normal;
  a.radius = radius;
  a.extent = (Vector3d::Ones() - normal.cwiseAbs()) * 2 * radius;
  a.delta = delta;
  setup.anomalies.push_back(a);
  setup.scene.stains.push_back({centre, radius});
}

void crack(SceneSetup& setup, int id, const std::vector<Vector3d>& polyline, Vector3d normal, double delta) {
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
    a.extent = (a.b - a.a).cwiseAbs() + (Vector3d::Ones() - normal.cwiseAbs()) * 0.016;
    a.delta = delta;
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
  s.addBox({lo, hi, material, cell, hotDelta});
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

void registerScene(const std::string& name, std::function<SceneSetup()> make) {
  if (name == "plaza" || name == "hall") throw UsageError("registerScene: '" + name + "' is a built-in scene");
  registeredScenes()[name] = std::move(make);
}

SceneSetup buildScene(const std::string& name) {
  if (name == "plaza") return plaza();
  if (name == "hall") return hall();
  if (const auto it = registeredScenes().find(name); it != registeredScenes().end()) return it->second();
  if (name.size() > 5 && (name.ends_with(".yaml") || name.ends_with(".yml"))) return readSceneYaml(name);
  throw InputError("scene: unknown scene '" + name + "' (known: plaza, hall, or a scene .yaml file)");
}

}  // namespace thermomap::drivers::sim

#pragma once
// The built-in scenes, modelled on the paper's experiments, with their planted anomalies and
// the walking loop the handheld rig follows through them.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "drivers/sim/scene.hpp"

namespace thermomap::drivers::sim {

enum class AnomalyKind { HotSpot, ColdDamp, Crack };
const char* anomalyKindName(AnomalyKind kind);  // "hot_spot", "cold_damp", "crack"

// A planted anomaly. Hot spots are whole boxes (box >= 0); damp zones are discs of `radius` on
// a wall plane; cracks are segments a-b. centre/extent describe the region in the scene frame.
struct Anomaly {
  int id = 0;
  AnomalyKind kind = AnomalyKind::HotSpot;
  std::string label;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();  // full size along x y z
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // wall normal (damp zones, cracks)
  double delta = 0;                                  // K relative to the surrounding surface
  int box = -1;
  double radius = 0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double temperature = 0;  // degrees C at the anomaly centre, filled by the thermal model
};

// Hand-held walking loop: an ellipse around `centre` at ~1.2 m/s, the rig facing `lookAt`
// with a sway, plus step bob.
struct WalkPlan {
  Eigen::Vector2d centre{0, 0};
  double semiX = 8, semiY = 4;   // m
  double height = 1.4;           // m above ground
  double speed = 1.2;            // m/s mean
  Eigen::Vector3d lookAt{0, 10, 2};
  double phase = 0;              // start angle on the ellipse, rad
};

struct SceneSetup {
  std::string name;
  Scene scene;
  std::vector<Anomaly> anomalies;
  WalkPlan walk;
};

const std::vector<std::string>& sceneNames();  // {"plaza", "hall"}
// A built-in scene by name, or a scene description file (*.yaml, see parseSceneYaml). Throws
// InputError naming the scene and the known ones.
SceneSetup buildScene(const std::string& name);

// Scene description YAML: materials (name, texture, albedo [r g b], emissivity, solar_gain,
// lag_hours, glass), boxes (min, max, material, cell), anomalies (kind hot_spot: min, max,
// material, delta, label; cold_damp: centre, normal, radius, delta; crack: points, normal,
// delta) and walk (centre [x y], semi_axes [a b], height, speed, look_at, phase_deg). Unknown
// keys and bad values are InputErrors naming `source` and the field.
SceneSetup parseSceneYaml(const std::string& text, const std::string& source = "scene YAML");
SceneSetup readSceneYaml(const std::string& path);

}  // namespace thermomap::drivers::sim

#pragma once
// The built-in scenes, modelled on the paper's experiments, with their planted anomalies and
// the walking loop the handheld rig follows through them.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "drivers/sim/route.hpp"
#include "drivers/sim/scene.hpp"

namespace thermomap::drivers::sim {

enum class AnomalyKind { HotSpot, ColdDamp, Crack, HotPipe };
const char* anomalyKindName(AnomalyKind kind);  // "hot_spot", "cold_damp", "crack", "hot_pipe"
bool isHot(AnomalyKind kind);                   // hot spots and hot pipes; the rest are cold

// A planted anomaly. Hot spots are whole boxes (box >= 0) or discs of `radius` on a surface;
// damp zones are discs of `radius` on a surface; cracks are segments a-b on a surface; a hot pipe
// is the stretch a-b of a pipe of `radius`. Discs and cracks reach the surface points facing
// `normal` within `depth` of their plane (more than a wall's 3 cm on a curved surface).
// centre/extent/axes describe the region in the scene frame (extent along the axes' columns).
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
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  double depth = 0.03;
  double temperature = 0;  // degrees C at the anomaly centre, filled by the thermal model
};

// Hand-held walking loop: an ellipse around `centre` at ~1.2 m/s, the rig facing `lookAt`
// with a sway, plus step bob (the `walk` motion). `route` is the scene's loop for the
// `handheld` motion; empty, one is derived from the ellipse (handheldRoute).
struct WalkPlan {
  Eigen::Vector2d centre{0, 0};
  double semiX = 8, semiY = 4;   // m
  double height = 1.4;           // m above ground
  double speed = 1.2;            // m/s mean
  Eigen::Vector3d lookAt{0, 10, 2};
  double phase = 0;              // start angle on the ellipse, rad
  std::vector<RouteWaypoint> route;
};

struct SceneSetup {
  std::string name;
  Scene scene;
  std::vector<Anomaly> anomalies;
  WalkPlan walk;
};

const std::vector<std::string>& sceneNames();  // {"plaza", "hall", "plant"}
// A built-in scene by name, a generated yard "random:SEED" (SEED a decimal whole number; the
// same seed, the same scene), or a scene description file (*.yaml, see parseSceneYaml). Throws
// InputError naming the scene and the known ones (a bad SEED: naming --scene).
SceneSetup buildScene(const std::string& name);

// Scene description YAML: materials (name, texture, albedo [r g b], emissivity, solar_gain,
// lag_hours, glass), boxes (min, max, material, cell, yaw_deg), cylinders (a, b, radius,
// material, cell, caps, fluid_temperature, coupling), planes (origin, u, v, material, cell),
// prisms (profile, extrusion, material, cell), meshes (file, material, translation,
// rotation_deg, scale; a relative file is relative to the folder of `source`), anomalies (kind
// hot_spot: min, max, material or centre, normal, radius, depth; cold_damp: centre, normal,
// radius, depth; crack: points, normal, depth; hot_pipe: a, b, radius; each with delta and
// label; normals any unit vector) and walk (centre [x y], semi_axes [a b], height, speed, look_at, phase_deg, route:
// [{t, position [x y z], yaw_deg, pitch_deg, hold}]). Unknown
// keys and bad values are InputErrors naming `source` and the field.
SceneSetup parseSceneYaml(const std::string& text, const std::string& source = "scene YAML");
SceneSetup readSceneYaml(const std::string& path);

}  // namespace thermomap::drivers::sim

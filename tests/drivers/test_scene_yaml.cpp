// Scene description YAML: a small scene is simulated like the built-in ones, and bad input is
// one clear error naming the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "drivers/sim/scenes.hpp"
#include "drivers/sim/simulator.hpp"
#include "drivers/sim_fixture.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;

namespace {

const char* kYard = R"(
name: yard
materials:
  - {name: concrete, texture: concrete, albedo: [0.5, 0.5, 0.5], emissivity: 0.95, solar_gain: 30, lag_hours: 2}
  - {name: metal, texture: metal, albedo: [0.6, 0.6, 0.6], emissivity: 0.9}
boxes:
  - {min: [-20, -20, -0.2], max: [20, 20, 0], material: concrete, cell: 0.2}
  - {min: [-8, 6, 0], max: [8, 6.3, 4], material: concrete}
anomalies:
  - {kind: hot_spot, label: junction box, min: [1, 5.8, 1], max: [1.5, 6, 1.5], material: metal, delta: 20}
  - {kind: cold_damp, centre: [-3, 6, 1], normal: [0, -1, 0], radius: 0.5, delta: -3}
  - {kind: crack, points: [[3, 6, 0.5], [3.5, 6, 1.5], [3.2, 6, 2.5]], normal: [0, -1, 0], delta: -0.8}
walk: {centre: [0, 0], semi_axes: [4, 2], height: 1.4, speed: 1.0, look_at: [0, 6, 1.5], phase_deg: -90}
)";

std::string error(const std::string& text) {
  try {
    parseSceneYaml(text, "scene.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SceneYaml, ASceneFileIsSimulatedLikeTheBuiltInOnes) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("thermomap_yard_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << kYard;
  SimOptions o = test::noiseFreeOptions(path.string(), LidarModel::Avia, 1.0);
  const Simulator sim(o);
  std::filesystem::remove(path);
  EXPECT_EQ(sim.setup().name, "yard");
  ASSERT_EQ(sim.setup().anomalies.size(), 4u);  // a crack of two segments counts twice
  EXPECT_EQ(sim.setup().anomalies[0].kind, AnomalyKind::HotSpot);
  EXPECT_GT(sim.setup().anomalies[0].temperature, sim.environment().airTemperature + 15);
  EXPECT_LT(sim.setup().anomalies[1].temperature, sim.setup().anomalies[0].temperature - 15);
  const PointCloud cloud = sim.lidarScan(5);
  ASSERT_GT(cloud.size(), 5000u);
  const Nanoseconds start = cloud.stamp - o.startStamp;
  double worst = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    worst = std::max(worst, sim.setup().scene.distanceToSurface(
                                sim.T_S_sensor(Sensor::Lidar, toSeconds(start + cloud.timeOffset[i])) * cloud.points[i].cast<double>()));
  EXPECT_LT(worst, 1e-4);
}

TEST(SceneYaml, BadInputNamesTheField) {
  EXPECT_EQ(error("boxes:\n  - {min: [0,0,0], max: [1,1,1], material: stone}\n"),
            "scene.yaml: boxes[0].material: unknown material 'stone'");
  EXPECT_EQ(error("materials:\n  - {name: a, colour: red}\n"), "scene.yaml: materials[0].colour: unknown key");
  EXPECT_EQ(error("materials:\n  - {name: a}\nboxes:\n  - {min: [0,0,0], max: [1,0,1], material: a}\n"),
            "scene.yaml: boxes[0].max: must exceed min on every axis");
  EXPECT_EQ(error("materials:\n  - {name: a}\nboxes:\n  - {min: [0,0,0], max: [1,1,1], material: a, cell: 0}\n"),
            "scene.yaml: boxes[0].cell: must be positive");
  EXPECT_EQ(error("anomalies:\n  - {kind: fire}\n"),
            "scene.yaml: anomalies[0].kind: unknown kind 'fire' (expected hot_spot, cold_damp, crack or hot_pipe)");
  EXPECT_EQ(error("materials:\n  - {name: a, emissivity: 1.5}\n"), "scene.yaml: materials[0].emissivity: must be in (0, 1]");
  EXPECT_NE(error("boxes: [\n").find("scene.yaml: malformed YAML at line"), std::string::npos);
  EXPECT_EQ(error("materials: []\n"), "scene.yaml: boxes: a scene needs at least one primitive");
  try {
    buildScene("/nonexistent/scene.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scene.yaml: cannot open scene file");
  }
}

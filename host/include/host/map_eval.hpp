#pragma once
// Accuracy of a mapping run against a simulated sequence's truth (files only, so runs can be
// judged after the fact: `thermomap eval --run DIR --truth SIMDIR`):
//   trajectory  ATE RMSE of DIR/trajectory.tum against groundtruth.tum (host/trajectory_eval.hpp)
//   gravity     mean angle between the estimated and true gravity in the body frame over the
//               poses after the first 20 s (host/gravity_error.hpp): the map's tilt
//   geometry    distance of every voxel centroid of DIR/map.ply to the scene mesh (scene.ply),
//               after the trajectory's alignment when there is a trajectory
//   temperature share of observed surface voxels whose temperature is within 1 K of the true
//               surface temperature there (scene.ply temperature, interpolated), and whose
//               apparent_temperature is within 1 K of what the thermal camera sees there
//               (scene.ply apparent_temperature)
//   colour      mean absolute 8-bit difference to the noise-free levels (scene.ply seen_*)
//   anomalies   precision and recall of DIR/anomalies.json against anomalies_truth.json: a
//               planted anomaly is found when a detected cluster of the matching kind (hot for
//               hot spots, cold for damp and cracks) overlaps its box grown by `matchMargin`.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "host/anomalies.hpp"
#include "host/map_point.hpp"
#include "core/trajectory.hpp"

namespace thermomap::host {

struct Accuracy {
  std::optional<double> ateRmse;  // m
  std::optional<double> gravityErrorDeg;  // deg, no pose after the first 20 s: none
  double mapMean = 0, mapRms = 0, mapP95 = 0;  // m, voxel centroid to mesh
  bool mapAligned = false;  // map and anomalies moved by the trajectory's SE(3) alignment first
  std::size_t mapVoxels = 0;
  double temperatureWithin1K = 0;  // share of observed surface voxels, 0..1, against the surface truth
  double apparentWithin1K = 0;     // of the same voxels, apparent temperature against the apparent truth
  std::size_t temperatureVoxels = 0;
  double rgbMae = 0;  // 8-bit levels
  std::size_t rgbVoxels = 0;
  double anomalyPrecision = 0, anomalyRecall = 0;
  std::size_t anomaliesPlanted = 0, anomaliesFound = 0, anomaliesDetected = 0, anomaliesMatched = 0;
  // Per detected anomaly that matches a planted one: its id and the first match's label and kind.
  struct Match {
    int id = 0;
    std::string label, plantedKind;
  };
  std::vector<Match> anomalyMatches;
};

// Per voxel of the map, in its order (CloudCompare-style scalar fields for an error map):
// distance to the mesh (m, capped at 1) and measured minus true surface temperature (K; NaN where
// the voxel has no temperature or is farther than surfaceDistance from the mesh).
struct VoxelErrors {
  std::vector<float> distance, temperature;
};

struct EvalOptions {
  double surfaceDistance = 0.05;  // m: voxels this close to the mesh are surface voxels
  double matchMargin = 0.3;       // m
};

Accuracy evaluate(const std::vector<MapPoint>& map, const std::vector<Anomaly>& anomalies,
                  const Trajectory* estimate, const std::filesystem::path& truthDir, const EvalOptions& options = {},
                  VoxelErrors* errors = nullptr);
// summary.json's "accuracy" object (ate_rmse_m, gravity_error_deg, map_mean_m, map_rms_m, map_p95_m,
// temperature_within_1k, apparent_within_1k, rgb_mae, anomaly_precision, anomaly_recall, and the counts).
nlohmann::json accuracyJson(const Accuracy& accuracy);

Accuracy evaluateRun(const std::filesystem::path& runDir, const std::filesystem::path& truthDir,
                     const EvalOptions& options = {}, const std::filesystem::path& errorMap = {});

}  // namespace thermomap::host

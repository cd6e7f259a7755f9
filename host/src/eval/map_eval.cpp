#include "host/map_eval.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/trajectory_eval.hpp"
#include "host/gravity_error.hpp"
#include "host/map_export.hpp"
#include "scene_mesh.hpp"

namespace thermomap::host {
namespace {

struct PlantedAnomaly {
  std::string kind;  // hot_spot, hot_pipe, cold_damp, crack
  std::string label;
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes;  // columns
  Eigen::Vector3d extent;
};

std::vector<PlantedAnomaly> readPlanted(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open the planted anomalies");
  std::vector<PlantedAnomaly> out;
  try {
    const nlohmann::json doc = nlohmann::json::parse(in);
    for (const nlohmann::json& j : doc.at("anomalies")) {
      PlantedAnomaly a;
      a.kind = j.at("kind").get<std::string>();
      a.label = j.value("label", std::string());
      for (int i = 0; i < 3; ++i) {
        a.centre[i] = j.at("centre").at(std::size_t(i)).get<double>();
        a.extent[i] = j.at("extent").at(std::size_t(i)).get<double>();
        for (int k = 0; k < 3; ++k) a.axes(k, i) = j.at("axes").at(std::size_t(i)).at(std::size_t(k)).get<double>();
      }
      out.push_back(a);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not a planted-anomalies file: " + e.what());
  }
  return out;
}

// Whether the detected box [lo, hi] overlaps the planted oriented box grown by margin (tested
// with the detected box's corners and centre inside, or the planted centre inside the detected box).
bool overlaps(const Anomaly& d, const PlantedAnomaly& p, double margin) {
  const Eigen::Vector3d half = 0.5 * p.extent + Eigen::Vector3d::Constant(margin);
  const auto inside = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d local = p.axes.transpose() * (x - p.centre);
    return (local.cwiseAbs() - half).maxCoeff() <= 0;
  };
  if (inside(d.centroid)) return true;
  const Eigen::Vector3d lo = d.boxMin - Eigen::Vector3d::Constant(margin), hi = d.boxMax + Eigen::Vector3d::Constant(margin);
  return (p.centre.array() >= lo.array()).all() && (p.centre.array() <= hi.array()).all();
}

// The detected anomalies in the truth's frame.
std::vector<Anomaly> alignedTo(const Eigen::Isometry3d& T, std::vector<Anomaly> anomalies) {
  transformAnomalies(T, anomalies);
  return anomalies;
}

bool kindMatches(const std::string& detected, const std::string& planted) {
  return detected == (planted == "hot_spot" || planted == "hot_pipe" ? "hot" : "cold");
}

}  // namespace

Accuracy evaluate(const std::vector<MapPoint>& map, const std::vector<Anomaly>& detected, const Trajectory* estimate,
                  const std::filesystem::path& truthDir, const EvalOptions& options, VoxelErrors* errors) {
  Accuracy acc;
  if (errors) {
    errors->distance.assign(map.size(), 1.0f);
    errors->temperature.assign(map.size(), std::numeric_limits<float>::quiet_NaN());
  }
  // The map is judged in the truth's frame after the trajectory alignment (as the ATE is): the
  // odometry's first gravity estimate tilts the whole map by the accelerometer bias over g, a
  // few centimetres at 50 m that are the frame's choice, not the map's shape. Only where the
  // path spans a plane: along a line or at rest the alignment's rotation is noise.
  constexpr double kMinSpread = 1.0;  // m
  Eigen::Isometry3d T_truth_map = Eigen::Isometry3d::Identity();
  if (estimate) {
    try {
      const Trajectory truth = Trajectory::readTum(truthDir / "groundtruth.tum");
      if (const std::optional<GravityError> g = gravityError(*estimate, truth)) acc.gravityErrorDeg = g->meanDeg;
      const TrajectoryEvaluation ev = evaluateTrajectory(*estimate, truth);
      acc.ateRmse = ev.ateRmse;
      if (ev.planarSpread >= kMinSpread) {
        T_truth_map = ev.T_truth_estimate;
        acc.mapAligned = true;
      }
    } catch (const InputError&) {
      // fewer than 3 poses inside the truth's span: no ATE, the map as it is
    }
  }
  const SceneMesh mesh = readSceneMesh(truthDir / "scene.ply");
  const MeshIndex index(mesh, 0.25);
  constexpr double kFar = 1.0;  // distances are capped here (a voxel a metre off is simply wrong)
  std::vector<double> distances;
  distances.reserve(map.size());
  std::size_t within = 0, apparentWithin = 0;
  double rgbSum = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const MapPoint& p = map[i];
    const Eigen::Vector3d x = T_truth_map * Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    const std::optional<SurfaceHit> hit = index.nearest(x, kFar);
    distances.push_back(hit ? hit->distance : kFar);
    if (errors) errors->distance[i] = float(distances.back());
    if (!hit || hit->distance > options.surfaceDistance) continue;
    const auto& tri = mesh.triangles[std::size_t(hit->triangle)];
    double truthC = 0, truthApparentC = 0;
    Eigen::Vector3d truthRgb = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      truthC += hit->barycentric[c] * double(mesh.surface[std::size_t(tri[std::size_t(c)])]);
      truthApparentC += hit->barycentric[c] * double(mesh.apparent[std::size_t(tri[std::size_t(c)])]);
      truthRgb += hit->barycentric[c] * mesh.seen[std::size_t(tri[std::size_t(c)])];
    }
    if (std::isfinite(p.temperature)) {
      ++acc.temperatureVoxels;
      within += std::abs(double(p.temperature) - truthC) <= 1.0;
      apparentWithin += std::abs(double(p.apparentTemperature) - truthApparentC) <= 1.0;
      if (errors) errors->temperature[i] = float(double(p.temperature) - truthC);
    }
    if (p.coloured()) {
      ++acc.rgbVoxels;
      rgbSum += (Eigen::Vector3d(p.rgb.x, p.rgb.y, p.rgb.z) - truthRgb).cwiseAbs().mean();
    }
  }
  acc.mapVoxels = distances.size();
  if (!distances.empty()) {
    double sum = 0, sum2 = 0;
    for (double d : distances) {
      sum += d;
      sum2 += d * d;
    }
    acc.mapMean = sum / double(distances.size());
    acc.mapRms = std::sqrt(sum2 / double(distances.size()));
    const std::size_t k = std::min(distances.size() - 1, std::size_t(0.95 * double(distances.size())));
    std::nth_element(distances.begin(), distances.begin() + std::ptrdiff_t(k), distances.end());
    acc.mapP95 = distances[k];
  }
  acc.temperatureWithin1K = acc.temperatureVoxels ? double(within) / double(acc.temperatureVoxels) : 0;
  acc.apparentWithin1K = acc.temperatureVoxels ? double(apparentWithin) / double(acc.temperatureVoxels) : 0;
  acc.rgbMae = acc.rgbVoxels ? rgbSum / double(acc.rgbVoxels) : 0;

  const std::vector<PlantedAnomaly> planted = readPlanted(truthDir / "anomalies_truth.json");
  const std::vector<Anomaly> anomalies = alignedTo(T_truth_map, detected);
  acc.anomaliesPlanted = planted.size();
  acc.anomaliesDetected = anomalies.size();
  for (const PlantedAnomaly& p : planted)
    acc.anomaliesFound += std::any_of(anomalies.begin(), anomalies.end(), [&](const Anomaly& d) {
      return kindMatches(d.kind, p.kind) && overlaps(d, p, options.matchMargin);
    });
  for (const Anomaly& d : anomalies) {
    const auto match = std::find_if(planted.begin(), planted.end(), [&](const PlantedAnomaly& p) {
      return kindMatches(d.kind, p.kind) && overlaps(d, p, options.matchMargin);
    });
    if (match == planted.end()) continue;
    ++acc.anomaliesMatched;
    acc.anomalyMatches.push_back({d.id, match->label, match->kind});
  }
  acc.anomalyRecall = planted.empty() ? 1.0 : double(acc.anomaliesFound) / double(planted.size());
  acc.anomalyPrecision = anomalies.empty() ? (planted.empty() ? 1.0 : 0.0) : double(acc.anomaliesMatched) / double(anomalies.size());
  return acc;
}

namespace {

nlohmann::json matchesJson(const std::vector<Accuracy::Match>& matches) {
  nlohmann::json list = nlohmann::json::array();
  for (const Accuracy::Match& m : matches) list.push_back({{"id", m.id}, {"label", m.label}, {"planted_kind", m.plantedKind}});
  return list;
}

}  // namespace

nlohmann::json accuracyJson(const Accuracy& a) {
  return {{"ate_rmse_m", a.ateRmse ? nlohmann::json(*a.ateRmse) : nlohmann::json(nullptr)},
          {"gravity_error_deg", a.gravityErrorDeg ? nlohmann::json(*a.gravityErrorDeg) : nlohmann::json(nullptr)},
          {"map_mean_m", a.mapMean},
          {"map_rms_m", a.mapRms},
          {"map_p95_m", a.mapP95},
          {"map_voxels", a.mapVoxels},
          {"temperature_within_1k", a.temperatureWithin1K},
          {"apparent_within_1k", a.apparentWithin1K},
          {"temperature_voxels", a.temperatureVoxels},
          {"rgb_mae", a.rgbMae},
          {"rgb_voxels", a.rgbVoxels},
          {"map_aligned_to_truth", a.mapAligned},
          {"anomaly_precision", a.anomalyPrecision},
          {"anomaly_recall", a.anomalyRecall},
          {"anomalies_planted", a.anomaliesPlanted},
          {"anomalies_found", a.anomaliesFound},
          {"anomalies_detected", a.anomaliesDetected},
          {"anomaly_matches", matchesJson(a.anomalyMatches)}};
}

Accuracy evaluateRun(const std::filesystem::path& runDir, const std::filesystem::path& truthDir,
                     const EvalOptions& options, const std::filesystem::path& errorMap) {
  const std::vector<MapPoint> map = readMapPly(runDir / "map.ply");
  const std::vector<Anomaly> anomalies = readAnomaliesJson(runDir / "anomalies.json");
  std::optional<Trajectory> estimate;
  if (std::filesystem::exists(runDir / "trajectory.tum")) estimate = Trajectory::readTum(runDir / "trajectory.tum");
  VoxelErrors errors;
  const Accuracy a = evaluate(map, anomalies, estimate ? &*estimate : nullptr, truthDir, options,
                              errorMap.empty() ? nullptr : &errors);
  if (!errorMap.empty())
    writePly(errorMap, map, {{"distance_error", errors.distance}, {"temperature_error", errors.temperature}});
  return a;
}

}  // namespace thermomap::host

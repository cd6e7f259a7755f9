#pragma once
// One mapping job from input to output folder, shared by `thermomap map` and `thermomap bench`:
// messages from a bag or from the simulator (in memory), the pipeline, then the outputs in DIR:
// map.ply/.pcd/.vtp, trajectory.tum, anomalies.json/.csv, snapshots/*.png, summary.json (and,
// with truth, its accuracy object).
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "drivers/sim/simulator.hpp"
#include "host/pipeline_config.hpp"

namespace thermomap::gpu {
class Context;
}

namespace thermomap::host {

struct MapRunOptions {
  std::filesystem::path out = "thermomap-out";
  std::filesystem::path bag;          // recorded input (with rig)
  std::filesystem::path rig;          // rig YAML; default: rig.yaml beside the bag
  std::optional<drivers::sim::SimOptions> simulate;  // in-memory simulated input instead of a bag
  std::filesystem::path poses;        // a TUM trajectory (T_W_I) instead of the odometry
  std::filesystem::path truth;        // simulated sequence folder: accuracy in the summary
  PipelineConfig config;
  bool snapshots = true;
  int snapshotWidth = 1280, snapshotHeight = 800;
  bool exports = true;                // map files, trajectory, anomalies
  std::function<void(double fraction, double framesPerSecond)> progress;
};

// Runs the job, writes the outputs and returns summary.json's content.
nlohmann::json runMapping(gpu::Context& context, const MapRunOptions& options);

}  // namespace thermomap::host

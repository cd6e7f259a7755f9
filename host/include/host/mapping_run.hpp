#pragma once
// One mapping job from input to output folder, shared by `thermomap map` and `thermomap bench`:
// messages from a bag, from the simulator (in memory) or from another input (the live rig), the
// pipeline, then the outputs in DIR:
// map.ply/.pcd/.vtp, trajectory.tum, anomalies.json/.csv, (when asked) map.las, map.glb, tiles/,
// snapshots/*.png, summary.json (and, with truth, its accuracy object).
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/emissivity_zones.hpp"
#include "core/rig.hpp"
#include "drivers/sensor_message.hpp"
#include "drivers/sensor_sync.hpp"
#include "drivers/sim/simulator.hpp"
#include "host/georef.hpp"
#include "host/gis_export.hpp"
#include "host/pipeline_config.hpp"

namespace thermomap::gpu {
class Context;
}

namespace thermomap::host {

// An input other than a bag or the simulator (the live rig, see live_map_input.hpp): play() hands
// its messages to feed and returns at the input's end. merger is the pipeline's SensorSync, which
// orders them: an input whose streams come with different delays declares them on it
// (setLiveStreams) before its first message. Then describe() is summary.json's "input", and
// counters() adds the input's own counters (its merge's among them) to summary.json's.
struct MapRunInput {
  using Feed = std::function<void(drivers::SensorMessage)>;
  Rig rig;
  std::function<void(drivers::SensorSync& merger, const Feed& feed)> play;
  std::function<nlohmann::json()> describe;
  std::function<nlohmann::json(const drivers::SensorSync& merger)> counters;
};

struct MapRunOptions {
  std::filesystem::path out = "thermomap-out";
  std::filesystem::path bag;          // recorded input (with rig)
  std::filesystem::path rig;          // rig YAML; default: rig.yaml beside the bag
  std::optional<drivers::sim::SimOptions> simulate;  // in-memory simulated input instead of a bag
  // Simulated input: render the whole sequence first and time the replay from memory (the
  // benchmark: the GPU's work may then overlap the next scan's odometry, as with a bag or the
  // live rig). Otherwise the simulator renders between messages and the pipeline's time is
  // taken with each message's GPU work settled (it must not run on uncounted beside the renderer).
  bool renderFirst = false;
  std::optional<MapRunInput> input;                  // or this input
  std::filesystem::path poses;        // a TUM trajectory (T_W_I) instead of the odometry
  std::filesystem::path truth;        // simulated sequence folder: accuracy in the summary
  PipelineConfig config;
  // --site: emissivity zones applied per voxel (host/surface_temperature.hpp), named in
  // summary.json by siteName; none: config.radiometry for every voxel.
  std::optional<EmissivityZones> site;
  std::string siteName;
  // An in-memory simulated sequence without `site`: its scene's own zones, as the simulator
  // writes them beside a recorded sequence.
  bool sceneSite = false;
  // --georef: where the map lies on the site; summary.json and anomalies.json then give the
  // anomalies' positions in its CRS as well.
  std::optional<Georeference> georef;
  bool snapshots = true;
  int snapshotWidth = 1280, snapshotHeight = 800;
  bool exports = true;                // map files, trajectory, anomalies
  // --export: LAS, GLB, 3D Tiles beside them (host/gis_export.hpp's names), in the georef's CRS.
  std::vector<GisFormat> gisExports;
  std::function<void(double fraction, double framesPerSecond)> progress;
  // Called once for a bag with a mono16 thermal topic: which scale turns its counts into degrees C
  // and where it comes from (the bag's recorded thermal radiometry, or the rig's).
  std::function<void(const std::string& line)> note;
  // Called once with drivers::salvageWarning's line when the bag ended early (the run goes on).
  std::function<void(const std::string& line)> warning;
  // An input with no known end: called about every 0.25 s with what is mapped so far.
  std::function<void(std::size_t frames, std::uint64_t scansMapped)> openProgress;
  // The command that made the run (kept in its store, for `map --resume`), and whether this run
  // continues the killed run whose store is in `out` (MappingPipeline::resumeAt).
  std::vector<std::string> commandLine;
  bool resume = false;
};

// Runs the job, writes the outputs and returns summary.json's content.
nlohmann::json runMapping(gpu::Context& context, const MapRunOptions& options);
// The command (its MapRunOptions::commandLine) that made the killed run in runDir, and the
// folder it ran in (its relative paths are from there), read from its store; InputError naming
// the store when there is none, or the run finished.
struct ResumableCommand {
  std::vector<std::string> arguments;
  std::filesystem::path workingDirectory;  // empty: not recorded
};
ResumableCommand resumableMapCommand(const std::filesystem::path& runDir);

}  // namespace thermomap::host

#include "host/mapping_run.hpp"

#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "drivers/atomic_file.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/playback.hpp"
#include "drivers/sim/recorder.hpp"
#include "host/anomalies.hpp"
#include "host/colormap.hpp"
#include "host/map_eval.hpp"
#include "host/map_export.hpp"
#include "host/mapping_pipeline.hpp"
#include "host/snapshot.hpp"
#include "host/surface.hpp"
#include "pose_sources.hpp"

namespace thermomap::host {
namespace {

using Clock = std::chrono::steady_clock;

void writeSnapshots(gpu::Context& context, const std::filesystem::path& dir, const std::vector<MapPoint>& points,
                    const std::vector<std::int8_t>& semantic, double voxelSize, const MapRunOptions& o,
                    nlohmann::json& files) {
  std::filesystem::create_directories(dir);
  struct Shot {
    const char* name;
    RenderMode mode;
    const char* view;
    bool section;
  };
  const Shot shots[] = {{"overview_rgb.png", RenderMode::Rgb, "iso", false},
                        {"overview_temperature.png", RenderMode::Temperature, "iso", false},
                        {"overview_fused.png", RenderMode::Fused, "iso", false},
                        {"overview_semantic.png", RenderMode::Semantic, "iso", false},
                        {"section_temperature.png", RenderMode::Temperature, "top", true}};
  double zLo = 1e300;
  for (const MapPoint& p : points) zLo = std::min(zLo, double(p.position.z));
  for (const Shot& s : shots) {
    SnapshotOptions so;
    so.mode = s.mode;
    so.view = s.view;
    so.width = o.snapshotWidth;
    so.height = o.snapshotHeight;
    so.frameObserved = true;
    // The fused overview blends as this run's fusion does.
    so.wHot = o.config.fusion.wHot;
    so.wBase = o.config.fusion.wBase;
    so.fusedColormap = parseColormap(o.config.colormap);
    if (s.mode == RenderMode::Semantic) so.semantic = semantic;
    // The cross section: everything below 1.5 m above the floor, seen from above (a floor plan).
    if (s.section) so.sections.push_back(Eigen::Vector4d(0, 0, -1, zLo + 1.5));
    writePng(dir / s.name, renderSnapshot(context, points, so, voxelSize));
    files.push_back((std::filesystem::path("snapshots") / s.name).string());
  }
}

}  // namespace

nlohmann::json runMapping(gpu::Context& context, const MapRunOptions& o) {
  if (int(!o.bag.empty()) + int(o.simulate.has_value()) + int(o.input.has_value()) != 1)
    throw UsageError("map: give one input: a bag, a simulated sequence or a live rig");
  std::optional<drivers::sim::Simulator> sim;
  Rig rig;
  if (o.input) {
    rig = o.input->rig;
  } else if (o.simulate) {
    sim.emplace(*o.simulate);
    rig = sim->rig();
  } else {
    const std::filesystem::path rigPath = o.rig.empty() ? o.bag.parent_path() / "rig.yaml" : o.rig;
    if (!std::filesystem::exists(rigPath))
      throw UsageError("map: no rig file (give --rig; " + rigPath.string() + " does not exist)");
    rig = drivers::readRigYaml(rigPath.string());
  }

  std::unique_ptr<PoseSource> poses;
  if (!o.poses.empty()) {
    poses = makeGivenPoses(Trajectory::readTum(o.poses), rig);
  } else {
    poses = makeDefaultPoses(rig, sim ? &*sim : nullptr);
  }
  // Made before the first message (GPU buffers, the map's table), and timed apart from the run.
  const auto setupStart = Clock::now();
  MappingPipeline pipeline(context, rig, o.config, std::move(poses));
  const double setupSeconds = std::chrono::duration<double>(Clock::now() - setupStart).count();

  double pipelineSeconds = 0;
  std::size_t messages = 0;
  const bool settleEach = sim && !o.renderFirst;
  Nanoseconds firstStamp = 0, lastStamp = 0;
  auto nextProgress = Clock::now();
  const auto feed = [&](drivers::SensorMessage m) {
    const Nanoseconds s = drivers::stampOf(m);
    if (messages++ == 0) firstStamp = s;
    lastStamp = std::max(lastStamp, s);
    const auto start = Clock::now();
    pipeline.push(std::move(m));
    if (settleEach) pipeline.settle();
    const auto end = Clock::now();
    pipelineSeconds += std::chrono::duration<double>(end - start).count();
    if (o.openProgress && end >= nextProgress) {
      o.openProgress(pipeline.framesProcessed(), pipeline.counters().scansMapped);
      nextProgress = end + std::chrono::milliseconds(250);
    }
  };
  const auto feedCopy = [&](const drivers::SensorMessage& m) {
    feed(m);
    return true;
  };
  const auto wallStart = Clock::now();
  std::optional<Clock::time_point> replayStart;  // renderFirst: the replay's wall time is the pipeline's
  if (o.input) {
    o.input->play(feed);
  } else if (sim && o.renderFirst) {
    std::vector<drivers::SensorMessage> rendered;
    drivers::sim::playSequence(*sim, [&](const drivers::SensorMessage& m) {
      rendered.push_back(m);
      return true;
    });
    replayStart = Clock::now();
    for (std::size_t i = 0; i < rendered.size(); ++i) {
      feed(std::move(rendered[i]));
      if (o.progress && i % 64 == 0)
        o.progress(double(i) / double(rendered.size()),
                   pipelineSeconds > 0 ? double(pipeline.framesProcessed()) / pipelineSeconds : 0);
    }
  } else if (sim) {
    drivers::sim::playSequence(*sim, feedCopy, [&](double f) {
      if (o.progress) o.progress(f, pipelineSeconds > 0 ? double(pipeline.framesProcessed()) / pipelineSeconds : 0);
    });
  } else {
    playBag(o.bag, rig, feedCopy, [&](double f) {
      if (o.progress) o.progress(f, pipelineSeconds > 0 ? double(pipeline.framesProcessed()) / pipelineSeconds : 0);
    });
  }
  {
    const auto start = Clock::now();
    pipeline.finish();
    pipelineSeconds += std::chrono::duration<double>(Clock::now() - start).count();
    if (replayStart) pipelineSeconds = std::chrono::duration<double>(Clock::now() - *replayStart).count();
  }
  const double wallSeconds = std::chrono::duration<double>(Clock::now() - wallStart).count();
  // For a bag the whole replay (reading and decoding included) is the pipeline's time; the
  // simulator's rendering is not.
  const double runSeconds = sim ? pipelineSeconds : wallSeconds;

  const auto exportStart = Clock::now();
  const std::vector<gpu::VoxelRecord> voxels = pipeline.downloadMap();
  const double voxelSize = o.config.map.voxelSize;
  std::vector<MapPoint> points = compactMap(voxels, voxelSize);
  const std::vector<LocalSurface> surfaces = localSurfaces(points, voxelSize);
  // The semantic layer looks at the refined centroids (a thin line's profile is measured in its
  // plane, which the range noise of one-point voxels blurs), the surfaces stay those of the raw ones.
  const std::size_t refined = o.config.refineCentroids ? refineCentroids(points, surfaces, voxelSize) : 0;
  std::vector<int> anomalyOf;
  const std::vector<Anomaly> anomalies = findAnomalies(points, surfaces, voxelSize, o.config.anomalies, &anomalyOf);
  std::vector<std::int8_t> semantic(points.size(), 0);  // the snapshots mark hot and cold anomalies
  for (std::size_t i = 0; i < points.size(); ++i)
    if (anomalyOf[i] > 0) semantic[i] = anomalies[std::size_t(anomalyOf[i] - 1)].kind == "hot" ? 1 : -1;

  nlohmann::json files = nlohmann::json::array();
  std::filesystem::create_directories(o.out);
  if (o.exports) {
    for (const char* name : {"map.ply", "map.pcd", "map.vtp"}) {
      writeMap(o.out / name, points);
      files.push_back(name);
    }
    pipeline.trajectory().writeTum(o.out / "trajectory.tum");
    writeAnomaliesJson(o.out / "anomalies.json", anomalies);
    writeAnomaliesCsv(o.out / "anomalies.csv", anomalies);
    for (const char* name : {"trajectory.tum", "anomalies.json", "anomalies.csv"}) files.push_back(name);
  }
  if (o.snapshots && !points.empty()) writeSnapshots(context, o.out / "snapshots", points, semantic, voxelSize, o, files);
  const double exportSeconds = std::chrono::duration<double>(Clock::now() - exportStart).count();

  const PipelineCounters& c = pipeline.counters();
  const gpu::VoxelMapCounters mc = pipeline.mapCounters();
  const double dataSeconds = toSeconds(lastStamp - firstStamp);
  nlohmann::json summary;
  summary["input"] = o.input ? o.input->describe()
                   : sim   ? nlohmann::json{{"simulated", sim->setup().name}, {"duration_s", o.simulate->duration}}
                           : nlohmann::json{{"bag", o.bag.string()}};
  summary["pose_source"] = pipeline.poseSourceName();
  summary["map_voxels_every"] = pipeline.mapVoxelsEvery();  // "auto" resolved for this device
  summary["frames"] = pipeline.framesProcessed();
  summary["frames_per_second"] = runSeconds > 0 ? double(pipeline.framesProcessed()) / runSeconds : 0.0;
  summary["scans_per_second"] = runSeconds > 0 ? double(c.scansMapped) / runSeconds : 0.0;
  summary["data_seconds"] = dataSeconds;
  summary["run_seconds"] = runSeconds;
  summary["pipeline_seconds"] = pipelineSeconds;  // of run_seconds: in the pipeline (the rest: reading, waiting)
  summary["realtime_factor"] = runSeconds > 0 ? dataSeconds / runSeconds : 0.0;
  summary["export_seconds"] = exportSeconds;
  summary["setup_seconds"] = setupSeconds;  // the pipeline's construction, before the first message
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, t] : pipeline.stages()) {
    const double n = double(std::max<std::uint64_t>(t.calls, 1));
    stages[name] = {{"cpu_ms", t.cpuMs / n}, {"gpu_ms", t.gpuMs / n}, {"calls", t.calls}};
  }
  summary["stages"] = stages;
  nlohmann::json counters = {{"imu_samples", c.imuSamples},
                             {"scans", c.scans},
                             {"scans_mapped", c.scansMapped},
                             {"degenerate_scans", c.degenerateScans},
                             {"rgb_frames", c.rgbFrames},
                             {"thermal_frames", c.thermalFrames},
                             {"fused_pairs", c.fusedPairs},
                             {"rgb_only_frames", c.rgbOnlyFrames},
                             {"map_voxel_passes", c.mapVoxelPasses},
                             {"map_voxels_coloured", c.mapVoxelsColoured},
                             {"thermal_only_frames", c.thermalOnlyFrames},
                             {"frames_without_pose", c.framesWithoutPose},
                             {"frames_without_scan", c.framesWithoutScan},
                             {"dropped_frames", c.framesWithoutPose + c.framesWithoutScan},
                             {"voxels", points.size()},
                             {"voxels_with_temperature", std::count_if(points.begin(), points.end(), [](const MapPoint& p) { return std::isfinite(p.temperature); })},
                             {"voxels_without_thermal", std::count_if(points.begin(), points.end(), [](const MapPoint& p) { return !std::isfinite(p.temperature); })},
                             {"map_points", mc.points},
                             {"map_dropped_points", mc.dropped},
                             {"evicted_voxels", mc.evicted},
                             {"evictions_deferred", mc.evictionsDeferred},
                             {"restores_deferred", mc.restoresDeferred},
                             {"saturated_samples", mc.saturated},
                             {"saturated_merges", mc.saturatedMerges},
                             {"refined_centroids", refined},
                             {"restored_voxels", mc.restored},
                             {"oblique_views", mc.oblique},
                             {"map_grows", mc.grows},
                             {"anomalies_hot", std::count_if(anomalies.begin(), anomalies.end(), [](const Anomaly& a) { return a.kind == "hot"; })},
                             {"anomalies_cold", std::count_if(anomalies.begin(), anomalies.end(), [](const Anomaly& a) { return a.kind == "cold"; })}};
  nlohmann::json skipped = nlohmann::json::object();
  std::uint64_t skippedTotal = 0;
  for (const auto& [reason, n] : c.skipped) {
    skipped[reason] = n;
    skippedTotal += n;
  }
  counters["skipped_samples"] = skippedTotal;
  counters["skipped"] = skipped;
  if (o.input) {
    const nlohmann::json inputCounters = o.input->counters();
    for (const auto& [key, value] : inputCounters.items()) counters[key] = value;
  }
  summary["counters"] = counters;
  const MapMemory mem = pipeline.mapMemory();
  summary["map_memory"] = {{"gpu_bytes", mem.gpuBytes},
                           {"slots", mem.slots},
                           {"gpu_voxels", mem.gpuVoxels},
                           {"host_store_voxels", mem.hostStoreVoxels},
                           {"bytes_per_slot", double(mem.gpuBytes) / double(std::max<std::size_t>(mem.slots, 1))},
                           {"bytes_per_gpu_voxel", mem.gpuVoxels > 0 ? nlohmann::json(double(mem.gpuBytes) / double(mem.gpuVoxels))
                                                                      : nlohmann::json(nullptr)}};
  summary["outputs"] = files;

  std::filesystem::path truth = o.truth;
  if (truth.empty() && sim) {  // the truth of an in-memory sequence, written beside the outputs
    truth = o.out / "truth";
    std::filesystem::create_directories(truth);
    drivers::sim::writeGroundTruthTum(*sim, (truth / "groundtruth.tum").string());
    drivers::sim::writeScenePly(*sim, (truth / "scene.ply").string());
    drivers::sim::writeAnomaliesJson(*sim, (truth / "anomalies_truth.json").string());
  }
  if (truth.empty() && !o.bag.empty() && std::filesystem::exists(o.bag.parent_path() / "scene.ply")) truth = o.bag.parent_path();
  if (!truth.empty()) {
    summary["accuracy"] = accuracyJson(evaluate(points, anomalies, &pipeline.trajectory(), truth));
  }
  drivers::writeFileAtomically((o.out / "summary.json").string(), [&](std::ostream& out) { out << summary.dump(2) << "\n"; });
  return summary;
}

}  // namespace thermomap::host

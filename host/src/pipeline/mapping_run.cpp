#include "host/mapping_run.hpp"

#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "drivers/recorded_radiometry.hpp"
#include "drivers/recorded_thermal_status.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/playback.hpp"
#include "drivers/sim/recorder.hpp"
#include "drivers/sim/scene_zones.hpp"
#include "host/anomalies.hpp"
#include "host/camera_evidence.hpp"
#include "host/georef_json.hpp"
#include "core/colormap.hpp"
#include "host/map_eval.hpp"
#include "host/map_export.hpp"
#include "host/mapping_pipeline.hpp"
#include "host/run_snapshots.hpp"
#include "host/snapshot.hpp"
#include "host/store_export.hpp"
#include "host/surface.hpp"
#include "host/surface_temperature.hpp"
#include "host/levelling.hpp"
#include "pose_sources.hpp"
#include "run_store.hpp"

namespace thermomap::host {
namespace {

using Clock = std::chrono::steady_clock;
using Feed = std::function<void(drivers::SensorMessage)>;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// An RGB picture (CV_8UC3) as a PNG, atomically.
void writeRgbPng(const std::filesystem::path& path, const cv::Mat& rgb) {
  Snapshot s;
  s.width = rgb.cols;
  s.height = rgb.rows;
  s.rgba.resize(std::size_t(s.width) * std::size_t(s.height));
  for (int y = 0; y < rgb.rows; ++y)
    for (int x = 0; x < rgb.cols; ++x) {
      const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
      s.rgba[std::size_t(y) * std::size_t(s.width) + std::size_t(x)] =
          0xff000000u | std::uint32_t(c[0]) | (std::uint32_t(c[1]) << 8) | (std::uint32_t(c[2]) << 16);
    }
  writePng(path, s);
}

RunSnapshotOptions runSnapshotOptions(const MapRunOptions& o) {
  RunSnapshotOptions r;
  r.width = o.snapshotWidth;
  r.height = o.snapshotHeight;
  r.voxelSize = o.config.map.voxelSize;
  r.wHot = o.config.fusion.wHot;
  r.wBase = o.config.fusion.wBase;
  r.fusedColormap = parseColormap(o.config.colormap);
  return r;
}

// A bag's recorded thermal scale (`record`'s <thermal topic>/radiometry) converts its mono16
// counts instead of the rig's thermal.radiometry; o.note hears which scale and from where.
std::optional<drivers::RecordedRadiometry> recordedRadiometry(const MapRunOptions& o, const std::filesystem::path& rigPath,
                                                              drivers::BagReader& reader, Rig& rig) {
  if (rig.thermal.encoding != PixelFormat::Gray16) return std::nullopt;
  drivers::RecordedRadiometry recorded(reader, rig.thermal.imageTopic, rig.radiometry);
  if (o.note) o.note(rig.thermal.imageTopic + ": " + recorded.describe(rigPath.string() + " thermal.radiometry"));
  rig.radiometry = recorded.conversion();
  return recorded;
}

// The input's rig: the other input's, the simulator's (made here), or the rig file (--rig, else
// rig.yaml beside the bag) with the bag's recorded thermal scale, if any, in `thermal`. A bag is
// opened once, here, into `bag`.
Rig openInput(const MapRunOptions& o, std::optional<drivers::sim::Simulator>& sim, std::unique_ptr<drivers::BagReader>& bag,
              std::optional<drivers::RecordedRadiometry>& thermal) {
  if (int(!o.bag.empty()) + int(o.simulate.has_value()) + int(o.input.has_value()) != 1)
    throw UsageError("map: give one input: a bag, a simulated sequence or a live rig");
  if (o.input) return o.input->rig;
  if (o.simulate) {
    sim.emplace(*o.simulate);
    return sim->rig();
  }
  // A rosbag2 directory given as "DIR/" still has its rig.yaml beside it, not inside.
  const std::filesystem::path bagPath = o.bag.has_filename() ? o.bag : o.bag.parent_path();
  const std::filesystem::path rigPath = o.rig.empty() ? bagPath.parent_path() / "rig.yaml" : o.rig;
  if (!std::filesystem::exists(rigPath))
    throw UsageError("map: no rig file (give --rig; " + rigPath.string() + " does not exist)");
  Rig rig = drivers::readRigYaml(rigPath.string());
  bag = std::make_unique<drivers::BagReader>(o.bag.string());
  thermal = recordedRadiometry(o, rigPath, *bag, rig);
  return rig;
}

// The thermal camera's flat-field correction flags: the simulator's for an in-memory run, a
// bag's <thermal topic>/status where it has one (o.note hears which). Without them the pipeline
// finds frozen frames by content.
void useThermalStatus(MappingPipeline& pipeline, const MapRunOptions& o, const Rig& rig,
                      const drivers::sim::Simulator* sim, drivers::BagReader* bag) {
  if (sim) pipeline.setThermalStatus(drivers::RecordedThermalStatus(drivers::sim::thermalStatusChanges(*sim)));
  if (!bag) return;
  drivers::RecordedThermalStatus status(*bag, rig.thermal.imageTopic);
  const std::string topic = drivers::thermalStatusTopic(rig.thermal.imageTopic);
  if (o.note)
    o.note(rig.thermal.imageTopic + ": " +
           (status.recorded() ? "flat-field corrections flagged in the bag's " + topic + ": " +
                                    std::to_string(status.corrections()) + " (their frames are skipped)"
                              : "the bag has no " + topic + ": frames repeating the previous one are skipped as frozen"));
  pipeline.setThermalStatus(std::move(status));
}

// summary.json's "thermal": how frozen frames were found and how many were skipped.
nlohmann::json thermalJson(const MappingPipeline& pipeline) {
  const PipelineCounters& c = pipeline.counters();
  return {{"ffc_status", pipeline.thermalStatusRecorded() ? "recorded" : "absent"},
          {"ffc_frames_skipped", c.ffcFramesSkipped},
          {"frozen_frames_detected", c.frozenFramesDetected}};
}

std::unique_ptr<PoseSource> makePoses(const MapRunOptions& o, const Rig& rig, const drivers::sim::Simulator* sim) {
  if (!o.poses.empty()) return makeGivenPoses(Trajectory::readTum(o.poses), rig);
  return makeDefaultPoses(rig, sim);
}

// The replay's times and the data's span.
struct ReplayTimes {
  double pipelineSeconds = 0;  // in the pipeline (renderFirst: the whole replay from memory)
  double wallSeconds = 0;      // the whole replay, reading, decoding and rendering included
  std::size_t messages = 0;
  Nanoseconds firstStamp = 0, lastStamp = 0;
  drivers::BagSalvage salvage;  // of a bag input
};

// Plays the input into feed, calling progress with the share done where the input has an end.
// Returns when the replay from memory began (renderFirst), else nothing.
std::optional<Clock::time_point> playInput(MappingPipeline& pipeline, const MapRunOptions& o, const Rig& rig,
                                           const drivers::sim::Simulator* sim, drivers::BagReader* bag, const Feed& feed,
                                           const std::function<void(double)>& progress, drivers::BagSalvage& salvage) {
  const auto feedCopy = [&](const drivers::SensorMessage& m) {
    feed(m);
    return true;
  };
  if (o.input) {
    o.input->play(pipeline.sync(), feed);
  } else if (sim && o.renderFirst) {
    std::vector<drivers::SensorMessage> rendered;
    drivers::sim::playSequence(*sim, [&](const drivers::SensorMessage& m) {
      rendered.push_back(m);
      return true;
    });
    const Clock::time_point replayStart = Clock::now();
    for (std::size_t i = 0; i < rendered.size(); ++i) {
      feed(std::move(rendered[i]));
      if (i % 64 == 0) progress(double(i) / double(rendered.size()));
    }
    return replayStart;
  } else if (sim) {
    drivers::sim::playSequence(*sim, feedCopy, progress);
  } else {
    playBag(*bag, rig, feedCopy, progress, [&](const drivers::BagSalvage& s) {
      salvage = s;
      if (s.salvaged && o.warning) o.warning(drivers::salvageWarning(s));
    });
  }
  return std::nullopt;
}

// Feeds the whole input through the pipeline (its finish included), timing the pipeline's share.
ReplayTimes replayInput(MappingPipeline& pipeline, const MapRunOptions& o, const Rig& rig,
                        const drivers::sim::Simulator* sim, drivers::BagReader* bag,
                        const drivers::RecordedRadiometry* thermal) {
  ReplayTimes t;
  const bool settleEach = sim && !o.renderFirst;
  auto nextProgress = Clock::now();
  const Feed feed = [&](drivers::SensorMessage m) {
    if (thermal && m.topic == rig.thermal.imageTopic)  // recorded after a thermal mode change
      if (Image* image = std::get_if<Image>(&m.data)) thermal->rescale(*image);
    const Nanoseconds s = drivers::stampOf(m);
    if (t.messages++ == 0) t.firstStamp = s;
    t.lastStamp = std::max(t.lastStamp, s);
    const auto start = Clock::now();
    pipeline.push(std::move(m));
    if (settleEach) pipeline.settle();
    const auto end = Clock::now();
    t.pipelineSeconds += std::chrono::duration<double>(end - start).count();
    if (o.openProgress && end >= nextProgress) {
      o.openProgress(pipeline.framesProcessed(), pipeline.counters().scansMapped);
      nextProgress = end + std::chrono::milliseconds(250);
    }
  };
  const auto progress = [&](double f) {
    if (o.progress)
      o.progress(f, t.pipelineSeconds > 0 ? double(pipeline.framesProcessed()) / t.pipelineSeconds : 0);
  };
  const auto wallStart = Clock::now();
  const std::optional<Clock::time_point> replayStart = playInput(pipeline, o, rig, sim, bag, feed, progress, t.salvage);
  {
    const auto start = Clock::now();
    pipeline.finish();
    t.pipelineSeconds += secondsSince(start);
    if (replayStart) t.pipelineSeconds = secondsSince(*replayStart);
  }
  t.wallSeconds = secondsSince(wallStart);
  return t;
}

// The exported map: the compacted voxels (centroids refined where configured), its anomalies and
// the snapshots' labels.
struct MapProducts {
  std::vector<MapPoint> points;
  std::size_t refined = 0;
  std::size_t isolated = 0;  // stray voxels left out
  std::vector<Anomaly> anomalies;
  std::vector<std::int8_t> semantic;  // per point: 1 in a hot anomaly, -1 in a cold one, else 0
  std::vector<int> anomalyOf;         // per point: its anomaly's id, 0 for none
  std::vector<AnomalyEvidence> evidence;  // the cameras' pictures of the anomalies that have them
  Trajectory trajectory;              // T_G_I per mapped scan, levelled with the map
  SurfaceTemperatureReport radiometry;
  std::string siteName;               // the emissivity zones applied, if any
};

// The emissivity zones of a run: --site, else for an in-memory simulated sequence with
// sceneSite its scene's own.
struct SiteZones {
  std::optional<EmissivityZones> zones;
  std::string name;
};

SiteZones siteZones(const MapRunOptions& o, const drivers::sim::Simulator* sim) {
  if (o.site) return {o.site, o.siteName};
  if (o.sceneSite && sim) return {drivers::sim::sceneEmissivityZones(*sim), "scene " + sim->setup().name};
  return {};
}

MapProducts buildMap(const MappingPipeline& pipeline, const MapRunOptions& o, const SiteZones& site) {
  const PipelineConfig& config = o.config;
  MapProducts m;
  const std::vector<gpu::VoxelRecord> voxels = pipeline.downloadMap();
  const double voxelSize = config.map.voxelSize;
  m.points = compactMap(voxels, voxelSize);
  m.isolated = removeIsolatedVoxels(m.points, voxelSize, config.isolated);
  const std::vector<LocalSurface> surfaces = localSurfaces(m.points, voxelSize);
  // The semantic layer looks at the refined centroids (a thin line's profile is measured in its
  // plane, which the range noise of one-point voxels blurs), the surfaces stay those of the raw ones.
  m.refined = config.refineCentroids ? refineCentroids(m.points, surfaces, voxelSize) : 0;
  // The anomalies are judged on surface temperatures (a low-emissivity surface reflecting the
  // cold sky reads cold, and is not), each voxel in the zone of its refined centroid.
  m.radiometry = toSurfaceTemperature(m.points, config.radiometry, site.zones ? &*site.zones : nullptr, 0.0, pipeline.levelling());
  m.siteName = site.zones ? site.name : std::string();
  m.anomalies = findAnomalies(m.points, surfaces, voxelSize, config.anomalies, &m.anomalyOf);
  std::vector<Eigen::Vector3d> viewpoints;
  for (const StampedPose& p : pipeline.trajectory().poses()) viewpoints.push_back(p.T.translation());
  orientNormals(m.anomalies, viewpoints);
  if (const EvidenceKeeper* keeper = pipeline.evidence()) {
    m.evidence = anomalyEvidence(*keeper, m.anomalies, m.points, m.anomalyOf);
    const Nanoseconds epoch = pipeline.mapEpoch();
    for (const AnomalyEvidence& e : m.evidence)
      m.anomalies[std::size_t(e.id - 1)].bestView =
          AnomalyView{e.frame, double(e.stamp - epoch) * 1e-9, e.T_W_T.translation(), Eigen::Quaterniond(e.T_W_T.rotation()),
                      e.distanceM, e.incidenceDeg, e.spotC};
  }
  m.semantic.assign(m.points.size(), 0);
  for (std::size_t i = 0; i < m.points.size(); ++i)
    if (m.anomalyOf[i] > 0) m.semantic[i] = m.anomalies[std::size_t(m.anomalyOf[i] - 1)].kind == "hot" ? 1 : -1;
  // Levelled last: the semantic layer's cells are the map's voxels, in the frame they were built in.
  const Eigen::Matrix3d R_G_W = pipeline.levelling();
  levelPoints(R_G_W, m.points);
  levelAnomalies(R_G_W, m.anomalies);
  m.trajectory = levelled(R_G_W, pipeline.trajectory());
  return m;
}

// What an export of the run's store needs to give map.ply's points.
StoredMapFacts storedMapFacts(const MappingPipeline& pipeline, const MapRunOptions& o, const SiteZones& site,
                              const MapProducts& m) {
  StoredMapFacts f;
  f.R_G_W = pipeline.levelling();
  f.epoch = pipeline.mapEpoch();
  f.refineCentroids = o.config.refineCentroids;
  f.isolated = o.config.isolated;
  f.radiometry.emissivity = m.radiometry.emissivity;
  f.radiometry.reflectedC = m.radiometry.reflectedC;
  if (site.zones) f.zonesYaml = emissivityZonesYaml(*site.zones);
  return f;
}

// Writes the map files, trajectory, anomalies and snapshots as configured; returns their names.
nlohmann::json writeOutputs(gpu::Context& context, const MapRunOptions& o,
                            const MapProducts& m) {
  nlohmann::json files = nlohmann::json::array();
  std::filesystem::create_directories(o.out);
  if (o.exports) {
    // map.ply carries each voxel's anomaly id, so that `thermomap export` marks the same voxels.
    const std::vector<float> ids(m.anomalyOf.begin(), m.anomalyOf.end());
    writePly(o.out / "map.ply", m.points, "anomaly_id", ids);
    for (const char* name : {"map.pcd", "map.vtp"}) writeMap(o.out / name, m.points);
    for (const char* name : {"map.ply", "map.pcd", "map.vtp"}) files.push_back(name);
    m.trajectory.writeTum(o.out / "trajectory.tum");
    writeAnomaliesJson(o.out / "anomalies.json", m.anomalies, o.georef ? &*o.georef : nullptr);
    writeAnomaliesCsv(o.out / "anomalies.csv", m.anomalies);
    for (const char* name : {"trajectory.tum", "anomalies.json", "anomalies.csv"}) files.push_back(name);
    for (const GisFormat f : o.gisExports) {
      writeGisExport(f, gisOutputPath(o.out, f), m.points, m.anomalyOf, m.anomalies, o.georef ? &*o.georef : nullptr);
      files.push_back(gisOutputName(f));
    }
  }
  if (o.snapshots && !m.points.empty())
    for (const std::string& name : writeRunSnapshots(context, o.out / "snapshots", m.points, m.anomalyOf, m.anomalies,
                                                     runSnapshotOptions(o)))
      files.push_back(name);
  if (o.snapshots)
    for (const AnomalyEvidence& e : m.evidence)
      for (const auto& [camera, picture] : {std::pair{"thermal", &e.thermalRgb}, std::pair{"rgb", &e.visibleRgb}}) {
        if (picture->empty()) continue;
        const std::string name = "snapshots/anomaly_" + std::to_string(e.id) + "_" + camera + ".png";
        writeRgbPng(o.out / name, *picture);
        files.push_back(name);
      }
  return files;
}

// The input, with whether it was salvaged (false, 0, 0 for a whole bag and any other input).
nlohmann::json inputJson(const MapRunOptions& o, const drivers::sim::Simulator* sim, const drivers::BagSalvage& salvage) {
  nlohmann::json input = o.input ? o.input->describe()
                       : sim     ? nlohmann::json{{"simulated", sim->setup().name}, {"duration_s", o.simulate->duration}}
                                 : nlohmann::json{{"bag", o.bag.string()}};
  input["salvaged"] = salvage.salvaged;
  input["recovered_messages"] = salvage.recoveredMessages;
  input["lost_bytes"] = salvage.lostBytes;
  return input;
}

nlohmann::json stagesJson(const MappingPipeline& pipeline) {
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, t] : pipeline.stages()) {
    const double n = double(std::max<std::uint64_t>(t.calls, 1));
    stages[name] = {{"cpu_ms", t.cpuMs / n}, {"gpu_ms", t.gpuMs / n}, {"calls", t.calls}};
  }
  return stages;
}

// The pipeline's, the map's and the input's counters with the outputs' counts.
nlohmann::json countersJson(const MappingPipeline& pipeline, const MapRunOptions& o, const MapProducts& m) {
  const PipelineCounters& c = pipeline.counters();
  const PipelineQueue queue = pipeline.queue();
  const gpu::VoxelMapCounters mc = pipeline.mapCounters();
  const std::vector<MapPoint>& points = m.points;
  const std::vector<Anomaly>& anomalies = m.anomalies;
  nlohmann::json counters = {{"imu_samples", c.imuSamples},
                             {"scans", c.scans},
                             {"scans_mapped", c.scansMapped},
                             {"degenerate_scans", c.degenerateScans},
                             {"rgb_frames", c.rgbFrames},
                             {"thermal_frames", c.thermalFrames},
                             {"fused_pairs", c.fusedPairs},
                             {"rgb_only_frames", c.rgbOnlyFrames},
                             {"map_voxel_passes", c.mapVoxelPasses},
                             {"scan_only_submissions", c.scanOnlySubmissions},
                             {"submissions", queue.submissions},
                             {"host_waits", queue.hostWaits},
                             {"frame_waits", queue.frameWaits},
                             {"active_region_waits", queue.regionWaits},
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
                             {"active_region_shrinks", c.activeRegionShrinks},
                             {"restores_deferred", mc.restoresDeferred},
                             {"saturated_samples", mc.saturated},
                             {"saturated_merges", mc.saturatedMerges},
                             {"refined_centroids", m.refined},
                             {"isolated_voxels_removed", m.isolated},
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
    const nlohmann::json inputCounters = o.input->counters(pipeline.sync());
    for (const auto& [key, value] : inputCounters.items()) counters[key] = value;
  }
  return counters;
}

nlohmann::json mapMemoryJson(const MapMemory& mem, const MapStoreConfig& budgets) {
  const auto budget = [](double mb) { return mb > 0 ? nlohmann::json(std::size_t(mb * 1048576.0)) : nlohmann::json("device"); };
  return {{"gpu_bytes", mem.gpuBytes},
          {"slots", mem.slots},
          {"gpu_voxels", mem.gpuVoxels},
          {"host_store_voxels", mem.hostStoreVoxels},
          {"bytes_per_slot", double(mem.gpuBytes) / double(std::max<std::size_t>(mem.slots, 1))},
          {"bytes_per_gpu_voxel", mem.gpuVoxels > 0 ? nlohmann::json(double(mem.gpuBytes) / double(mem.gpuVoxels))
                                                     : nlohmann::json(nullptr)},
          {"peak_gpu_bytes", mem.peakGpuBytes},
          {"peak_host_bytes", mem.peakHostBytes},
          {"gpu_budget_bytes", budget(budgets.gpuBudgetMb)},
          {"host_budget_bytes", budgets.hostBudgetBytes()},
          {"process_peak_rss_bytes", processPeakRssBytes()}};
}

// summary.json's "evidence": the camera views kept of anomaly candidates, their memory, and the
// anomalies they gave pictures of.
nlohmann::json evidenceJson(const EvidenceKeeper& e, const MapProducts& m) {
  std::size_t views = 0;
  for (const EvidenceCandidate& c : e.candidates()) views += c.view.has_value();
  return {{"frames_looked", e.framesLooked()}, {"candidates", e.candidates().size()}, {"views", views},
          {"views_replaced", e.viewsReplaced()}, {"bytes", e.bytes()}, {"peak_bytes", e.peakBytes()},
          {"anomalies_with_pictures", m.evidence.size()}};
}

// summary.json's "configuration": the command and the settings that shape the map and its
// semantic layer (the rest are the pipeline YAML's defaults unless the command gave --config).
nlohmann::json configurationJson(const MapRunOptions& o) {
  const PipelineConfig& c = o.config;
  const AnomalyConfig& a = c.anomalies;
  return {{"command", o.commandLine},
          {"voxel_size_m", c.map.voxelSize},
          {"active_radius_m", c.activeRadius},
          {"fusion", {{"w_hot", c.fusion.wHot}, {"w_base", c.fusion.wBase}, {"colormap", c.colormap}}},
          {"radiometry",
           {{"emissivity", c.radiometry.emissivity},
            {"reflected_temperature_C", c.radiometry.reflectedC ? nlohmann::json(*c.radiometry.reflectedC) : nlohmann::json("auto")},
            {"site", o.site ? nlohmann::json(o.siteName) : nlohmann::json(nullptr)}}},
          {"anomalies",
           {{"hot_probability", a.hotProbability}, {"hot_delta_k", a.hotDeltaK}, {"hot_strong_delta_k", a.hotStrongDeltaK},
            {"cold_delta_k", a.coldDeltaK}, {"min_observations", a.minObservations}, {"min_voxels", a.minVoxels},
            {"merge_gap_m", a.mergeGap}, {"line_min_length_m", a.lineMinLengthM}}}};
}

// What summary.json says of a run, its accuracy aside.
struct RunRecord {
  const MapRunOptions& o;
  const drivers::sim::Simulator* sim;
  const MappingPipeline& pipeline;
  const ReplayTimes& replay;
  double setupSeconds, exportSeconds;
  const MapProducts& map;
  const nlohmann::json& files;
  const TileStore* store;  // the run's, if any
};

nlohmann::json summaryJson(const RunRecord& r) {
  const MappingPipeline& pipeline = r.pipeline;
  // For a bag the whole replay (reading and decoding included) is the pipeline's time; the
  // simulator's rendering is not.
  const double runSeconds = r.sim ? r.replay.pipelineSeconds : r.replay.wallSeconds;
  const double dataSeconds = toSeconds(r.replay.lastStamp - r.replay.firstStamp);
  nlohmann::json summary;
  summary["input"] = inputJson(r.o, r.sim, r.replay.salvage);
  summary["pose_source"] = pipeline.poseSourceName();
  summary["map_voxels_every"] = pipeline.mapVoxelsEvery();  // "auto" resolved for this device
  summary["frames"] = pipeline.framesProcessed();
  summary["frames_per_second"] = runSeconds > 0 ? double(pipeline.framesProcessed()) / runSeconds : 0.0;
  summary["scans_per_second"] = runSeconds > 0 ? double(pipeline.counters().scansMapped) / runSeconds : 0.0;
  summary["data_seconds"] = dataSeconds;
  summary["run_seconds"] = runSeconds;
  summary["pipeline_seconds"] = r.replay.pipelineSeconds;  // of run_seconds: in the pipeline (the rest: reading, waiting)
  summary["realtime_factor"] = runSeconds > 0 ? dataSeconds / runSeconds : 0.0;
  summary["export_seconds"] = r.exportSeconds;
  summary["setup_seconds"] = r.setupSeconds;  // the pipeline's construction, before the first message
  summary["stages"] = stagesJson(pipeline);
  summary["counters"] = countersJson(pipeline, r.o, r.map);
  summary["thermal"] = thermalJson(pipeline);
  summary["radiometry"] = surfaceTemperatureJson(r.map.radiometry, r.map.siteName);
  summary["map_memory"] = mapMemoryJson(pipeline.mapMemory(), r.o.config.store);
  if (r.store) summary["store"] = runStoreJson(*r.store);
  summary["outputs"] = r.files;
  summary["map_epoch_ns"] = pipeline.mapEpoch();
  if (const EvidenceKeeper* e = pipeline.evidence()) summary["evidence"] = evidenceJson(*e, r.map);
  summary["configuration"] = configurationJson(r.o);
  return summary;
}

// The folder with the ground truth to score against, if any: --truth; for an in-memory sequence
// its truth, written here beside the outputs; for a bag its folder where it holds scene.ply.
std::filesystem::path truthFolder(const MapRunOptions& o, const drivers::sim::Simulator* sim) {
  std::filesystem::path truth = o.truth;
  if (truth.empty() && sim) {
    truth = o.out / "truth";
    std::filesystem::create_directories(truth);
    drivers::sim::writeGroundTruthTum(*sim, (truth / "groundtruth.tum").string());
    drivers::sim::writeScenePly(*sim, (truth / "scene.ply").string());
    drivers::sim::writeAnomaliesJson(*sim, (truth / "anomalies_truth.json").string());
  }
  if (truth.empty() && !o.bag.empty() && std::filesystem::exists(o.bag.parent_path() / "scene.ply")) truth = o.bag.parent_path();
  return truth;
}

}  // namespace

nlohmann::json runMapping(gpu::Context& context, const MapRunOptions& o) {
  std::optional<drivers::sim::Simulator> sim;
  std::unique_ptr<drivers::BagReader> bag;
  std::optional<drivers::RecordedRadiometry> thermal;
  const Rig rig = openInput(o, sim, bag, thermal);
  const drivers::sim::Simulator* simulator = sim ? &*sim : nullptr;
  std::unique_ptr<PoseSource> poses = makePoses(o, rig, simulator);
  // Made before the first message (GPU buffers, the map's table), and timed apart from the run.
  const auto setupStart = Clock::now();
  std::unique_ptr<TileStore> tiles = makeRunStore(o);
  TileStore* store = tiles.get();  // the pipeline's from here
  MappingPipeline pipeline(context, rig, o.config, std::move(poses), std::move(tiles));
  if (o.resume) {
    ResumePoint from = resumePoint(*store);
    pipeline.resumeAt(from.jobs, std::move(from.resident), from.epoch);
  }
  const double setupSeconds = secondsSince(setupStart);
  useThermalStatus(pipeline, o, rig, simulator, bag.get());

  const ReplayTimes replay = replayInput(pipeline, o, rig, simulator, bag.get(), thermal ? &*thermal : nullptr);

  const auto exportStart = Clock::now();
  const SiteZones site = siteZones(o, simulator);
  if (store) pipeline.flushMapToStore();
  const MapProducts map = buildMap(pipeline, o, site);
  if (store) {
    writeStoredMapFacts(*store, storedMapFacts(pipeline, o, site, map));
    markRunFinished(*store);
  }
  nlohmann::json files = writeOutputs(context, o, map);
  if (store) files.push_back(kRunStoreName);
  const double exportSeconds = secondsSince(exportStart);

  nlohmann::json summary = summaryJson({o, simulator, pipeline, replay, setupSeconds, exportSeconds, map, files, store});
  if (o.georef) summary["georeference"] = georeferenceJson(*o.georef, map.anomalies);
  const std::filesystem::path truth = truthFolder(o, simulator);
  if (!truth.empty()) {
    summary["accuracy"] = accuracyJson(evaluate(map.points, map.anomalies, &map.trajectory, truth));
    summary["truth"] = std::filesystem::absolute(truth).string();
  }
  writeFileAtomically((o.out / "summary.json").string(), [&](std::ostream& out) { out << summary.dump(2) << "\n"; });
  return summary;
}

}  // namespace thermomap::host

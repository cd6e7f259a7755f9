// thermomap map: the whole pipeline from a bag, the live sensors of a rig (--live) or, with no
// input, a simulated and cached sequence, to the thermal voxel map, anomalies, snapshots and
// summary.json.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "core/emissivity_zones.hpp"
#include "core/error.hpp"
#include "drivers/sim/recorder.hpp"
#include "gpu/context.hpp"
#include "cli/commands.hpp"
#include "host/mapping_run.hpp"
#include "sim_cli.hpp"
#include "live_map_input.hpp"
#include "cli/live_rig.hpp"

namespace thermomap::host {
namespace {

struct MapArgs {
  std::string bag, rig, config, out = "thermomap-out", poses, truth, cache, georef;
  std::string site;                  // --site SITE.yaml or none
  double emissivity = 0.95;          // --emissivity (counted: over the pipeline YAML)
  std::string reflected;             // --reflected-temperature C or auto
  std::string exports;  // --export las,glb,3dtiles
  bool inMemory = false, noSnapshots = false, live = false, noStore = false;
  std::string resume;  // --resume DIR (main gives the killed run's command with it)
  double gpuBudgetMb = 0, hostBudgetMb = 0;  // --gpu-budget-mb, --host-budget-mb (counted: over the YAML)
  SimArgs sim;
};

// --no-store and the budgets over the pipeline YAML's map.*.
void applyStoreFlags(const MapArgs& a, const CLI::App& sub, MapStoreConfig& c) {
  if (a.noStore) c.onDisk = false;
  if (sub.get_option("--gpu-budget-mb")->count() > 0) {
    if (!(a.gpuBudgetMb > 0)) throw UsageError("map: --gpu-budget-mb must be positive");
    c.gpuBudgetMb = a.gpuBudgetMb;
  }
  if (sub.get_option("--host-budget-mb")->count() > 0) {
    if (!(a.hostBudgetMb > 0)) throw UsageError("map: --host-budget-mb must be positive");
    c.hostBudgetMb = a.hostBudgetMb;
  }
}

std::filesystem::path defaultCache() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "thermomap";
  if (const char* h = std::getenv("HOME"); h && *h) return std::filesystem::path(h) / ".cache" / "thermomap";
  return std::filesystem::temp_directory_path() / "thermomap-cache";
}

// The simulated sequence for these options, generated once and reused (its files are written
// atomically, so a complete set means a complete sequence).
std::filesystem::path cachedSequence(const MapArgs& a, const drivers::sim::SimOptions& o) {
  std::string key = a.sim.scene + "-" + a.sim.time + "-" + std::to_string(int(o.duration * 10)) + "ds-" + a.sim.lidar +
                    "-seed" + std::to_string(o.seed) + (o.noiseFree ? "-noisefree" : "") +
                    "-static" + std::to_string(int(o.staticStart * 10)) +
                    (o.motion == drivers::sim::Motion::Walk ? "" : std::string("-") + drivers::sim::motionName(o.motion)) +
                    "-v" + std::to_string(drivers::sim::kSequenceVersion);
  for (char& ch : key)
    if (ch == ':' || ch == '/') ch = '_';
  if (!a.sim.rig.empty() || !a.sim.outages.empty() || a.sim.dropRate > 0) {
    std::string custom = a.sim.rig + "|" + std::to_string(a.sim.dropRate);
    for (const std::string& outage : a.sim.outages) custom += "|" + outage;
    key += "-custom" + std::to_string(std::hash<std::string>{}(custom));
  }
  const std::filesystem::path dir = (a.cache.empty() ? defaultCache() : std::filesystem::path(a.cache)) / key;
  bool complete = true;
  for (const char* f : {"sequence.bag", "rig.yaml", "groundtruth.tum", "scene.ply", "anomalies_truth.json", "emissivity_zones.yaml"})
    complete = complete && std::filesystem::exists(dir / f);
  if (complete) {
    std::cerr << "map: using the cached simulated sequence " << dir.string() << "\n";
    return dir;
  }
  std::cerr << "map: simulating " << a.sim.scene << " at " << a.sim.time << " for " << o.duration << " s into " << dir.string()
            << " (cached for the next run)\n";
  const drivers::sim::Simulator sim(o);
  drivers::sim::writeSequence(sim, dir.string(), [&](double fraction, const std::string& note) {
    if (note == "sequence.bag" && int(fraction * 100) % 25 == 0) std::fprintf(stderr, "map: simulate %3.0f%%\n", 100 * fraction);
  });
  return dir;
}

// --bag as given, or the bag in it when it names a folder of `thermomap simulate` (rig.yaml with
// sequence.bag, sequence.mcap or sequence/), so that rig.yaml and the truth are found beside it.
std::filesystem::path bagOrSequence(const std::filesystem::path& given) {
  std::filesystem::path bag = given;
  if (!bag.has_filename()) bag = bag.parent_path();  // "sim/sequence/": the directory
  if (std::filesystem::is_directory(bag) && std::filesystem::exists(bag / "rig.yaml")) {
    const std::string inside = drivers::sim::findSequenceBag(bag.string());
    if (!inside.empty()) return inside;
  }
  return bag;
}

// --emissivity and --reflected-temperature over the pipeline YAML's radiometry.*.
void applyRadiometryFlags(const MapArgs& a, const CLI::App& sub, RadiometryConfig& r) {
  if (sub.get_option("--emissivity")->count() > 0) {
    if (!(a.emissivity > 0 && a.emissivity <= 1)) throw UsageError("map: --emissivity must be in (0, 1]");
    r.emissivity = a.emissivity;
  }
  if (a.reflected.empty()) return;
  if (a.reflected == "auto") {
    r.reflectedC.reset();
    return;
  }
  std::size_t end = 0;
  double c = 0;
  try {
    c = std::stod(a.reflected, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  if (end != a.reflected.size() || !(c > -273.15) || !std::isfinite(c))
    throw UsageError("map: --reflected-temperature must be degrees C above -273.15 or auto, not '" + a.reflected + "'");
  r.reflectedC = c;
}

// The emissivity zones: --site FILE, none with --site none; with neither, those the simulator
// wrote beside the sequence `map` simulated (simulated: its folder, else empty; an in-memory
// sequence takes its scene's zones in the run, MapRunOptions::sceneSite).
void chooseSite(const MapArgs& a, const std::filesystem::path& simulated, MapRunOptions& o) {
  std::filesystem::path file = a.site;
  if (a.site == "none") return;
  if (file.empty() && !simulated.empty() && std::filesystem::exists(simulated / "emissivity_zones.yaml"))
    file = simulated / "emissivity_zones.yaml";
  if (file.empty()) return;
  o.site = readEmissivityZones(file);
  o.siteName = file.string();
  std::cerr << "map: emissivity zones from " << o.siteName << " (" << o.site->zones.size() << " zones)\n";
}

class Progress {
 public:
  Progress() : tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}
  void operator()(double f, double fps) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = f > 0.01 ? elapsed * (1 - f) / f : 0;
    if (tty_) {
      const int width = 30, filled = int(f * width);
      std::fprintf(stderr, "\rmap [%s%s] %5.1f%%  %5.1f frames/s  ETA %4.0f s", std::string(std::size_t(filled), '=').c_str(),
                   std::string(std::size_t(width - filled), ' ').c_str(), 100 * f, fps, eta);
      if (f >= 1) std::fprintf(stderr, "\n");
    } else if (f >= nextLog_ || f >= 1) {
      std::fprintf(stderr, "map: %3.0f%% (%.1f frames/s, ETA %.0f s)\n", 100 * f, fps, eta);
      nextLog_ = f + 0.1;
    }
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  double nextLog_ = 0;
};

// With no known end (live): elapsed seconds, frames and the recent frame rate.
class LiveProgress {
 public:
  LiveProgress() : tty_(isatty(STDERR_FILENO) != 0) {}
  ~LiveProgress() {
    if (tty_ && printed_) std::fprintf(stderr, "\n");
  }
  LiveProgress(const LiveProgress&) = delete;
  LiveProgress& operator=(const LiveProgress&) = delete;
  void operator()(std::size_t frames, std::uint64_t scans) {
    const auto now = std::chrono::steady_clock::now();
    if (!printed_) start_ = rateStart_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double window = std::chrono::duration<double>(now - rateStart_).count();
    if (window >= 2) {
      rate_ = double(frames - rateFrames_) / window;
      rateStart_ = now;
      rateFrames_ = frames;
    }
    if (tty_) {
      std::fprintf(stderr, "\rmap: live %6.1f s  %zu frames  %5.1f frames/s  %llu scans mapped", elapsed, frames, rate_,
                   static_cast<unsigned long long>(scans));
    } else if (!printed_ || elapsed >= nextLog_) {
      std::fprintf(stderr, "map: live %.0f s, %zu frames (%.1f frames/s), %llu scans mapped\n", elapsed, frames, rate_,
                   static_cast<unsigned long long>(scans));
      nextLog_ = elapsed + 5;
    }
    printed_ = true;
  }

 private:
  bool tty_, printed_ = false;
  std::chrono::steady_clock::time_point start_, rateStart_;
  std::size_t rateFrames_ = 0;
  double rate_ = 0, nextLog_ = 0;
};

void printSummary(const nlohmann::json& s, const std::filesystem::path& out) {
  std::printf("map: outputs in %s\n", out.string().c_str());
  for (const auto& f : s["outputs"]) std::printf("  %s\n", (out / f.get<std::string>()).string().c_str());
  std::printf("  %s\n", (out / "summary.json").string().c_str());
  std::printf("frames %zu at %.1f frames/s (%.2fx real time), poses from %s\n", s["frames"].get<std::size_t>(),
              s["frames_per_second"].get<double>(), s["realtime_factor"].get<double>(), s["pose_source"].get<std::string>().c_str());
  const auto& c = s["counters"];
  std::printf("voxels %zu (%zu with temperature), anomalies: %zu hot, %zu cold; skipped samples %zu, dropped frames %zu\n",
              c["voxels"].get<std::size_t>(), c["voxels_with_temperature"].get<std::size_t>(),
              c["anomalies_hot"].get<std::size_t>(), c["anomalies_cold"].get<std::size_t>(),
              c["skipped_samples"].get<std::size_t>(), c["dropped_frames"].get<std::size_t>());
  if (s.contains("georeference")) {
    const auto& g = s["georeference"];
    std::printf("georeference: %s (%s)", g["crs"].get<std::string>().c_str(), g["crs_name"].get<std::string>().c_str());
    if (g["fit"]["fitted"].get<bool>())
      std::printf(", fitted to %zu control points: RMS %.3f m, worst %.3f m", g["fit"]["residuals_m"].size(),
                  g["fit"]["rms_m"].get<double>(), g["fit"]["max_m"].get<double>());
    std::printf("\n");
  }
  if (s.contains("accuracy")) {
    const auto& a = s["accuracy"];
    std::printf("accuracy: ATE %s m, map mean/RMS/p95 %.4f/%.4f/%.4f m, temperature within 1 K %.1f%% (apparent "
                "%.1f%%), RGB MAE %.1f, anomaly precision %.2f recall %.2f\n",
                a["ate_rmse_m"].is_null() ? "n/a" : std::to_string(a["ate_rmse_m"].get<double>()).c_str(),
                a["map_mean_m"].get<double>(), a["map_rms_m"].get<double>(), a["map_p95_m"].get<double>(),
                100 * a["temperature_within_1k"].get<double>(), 100 * a["apparent_within_1k"].get<double>(),
                a["rgb_mae"].get<double>(),
                a["anomaly_precision"].get<double>(), a["anomaly_recall"].get<double>());
  }
}

}  // namespace

Command addMapCommand(CLI::App& app, const GlobalOptions& options) {
  auto args = std::make_shared<MapArgs>();
  args->sim.duration = 30;
  Command c;
  c.app = app.add_subcommand("map", "Map a recorded sequence, a rig's live sensors (--live) or, with neither, a simulated "
                                    "sequence into a 3D thermal voxel map");
  c.app->add_option("--bag", args->bag, "Bag to map (IMU, LiDAR, RGB and thermal topics of the rig): ROS1 bag, MCAP "
                                        "file, SQLite3 file, rosbag2 directory, or a folder of thermomap simulate");
  c.app->add_flag("--live", args->live, "Map the live sensors of --rig (lidar.ouster, rgb.device, thermal.device) for "
                                        "--duration seconds (default: until Ctrl-C or SIGTERM)");
  c.app->add_option("--rig", args->rig, "Rig YAML (default: rig.yaml beside the bag; with no bag: the rig to simulate)");
  c.app->add_option("--config", args->config, "Pipeline YAML (voxel size, fusion, colouriser, anomalies)");
  c.app->add_option("--out", args->out, "Output directory")->capture_default_str();
  c.app->add_option("--poses", args->poses, "TUM trajectory (T_W_I) to map with instead of the odometry");
  c.app->add_option("--truth", args->truth, "Simulated sequence folder: accuracy in summary.json (default: the bag's folder when it holds the truth)");
  c.app->add_option("--cache", args->cache, "Folder for simulated sequences (default: $XDG_CACHE_HOME/thermomap or ~/.cache/thermomap)");
  c.app->add_flag("--in-memory", args->inMemory, "With no --bag: map the simulation directly, without writing a bag");
  c.app->add_flag("--no-snapshots", args->noSnapshots, "Skip the PNG snapshots");
  c.app->add_option("--georef", args->georef, "Site YAML (a CRS and a transform or control points): anomaly "
                                              "positions in that CRS in summary.json and anomalies.json");
  c.app->add_option("--export", args->exports, "Also write map.las, map.glb and/or tiles/ (3D Tiles; needs --georef): a "
                                               "comma-separated list of las, glb, 3dtiles");
  c.app->add_option("--site", args->site, "Emissivity zones YAML (regions of the map frame with their emissivity and "
                                          "reflected temperature), or none (default: the simulated sequence's "
                                          "emissivity_zones.yaml when map simulates it)");
  c.app->add_option("--emissivity", args->emissivity, "Emissivity of the voxels outside any zone, in (0, 1] "
                                                      "(default: the pipeline YAML's radiometry.emissivity, 0.95)");
  c.app->add_option("--reflected-temperature", args->reflected, "Reflected apparent temperature, degrees C, or auto (the "
                                                                "median apparent temperature of the map; default)");
  c.app->add_option("--resume", args->resume, "Continue the killed run whose store.sqlite is in DIR, with the command "
                                              "that made it (docs/cli.md)");
  c.app->add_flag("--no-store", args->noStore, "Keep the voxels outside the active region in RAM, not in DIR/store.sqlite");
  c.app->add_option("--gpu-budget-mb", args->gpuBudgetMb, "GPU memory the voxel table may take, MiB (default: "
                                                          "map.gpu_budget_mb, else what the device can bind)");
  c.app->add_option("--host-budget-mb", args->hostBudgetMb, "RAM the store's tiles may take, MiB (default: "
                                                            "map.host_budget_mb, else a quarter of the memory, at most 4096)");
  addSimOptions(*c.app, args->sim);
  CLI::App* sub = c.app;
  c.run = [args, &options, sub] {
    if (args->live) {  // before anything is read or opened
      if (args->rig.empty()) throw UsageError("map: --live needs --rig RIG.yaml (with lidar.ouster and the cameras' device:)");
      if (!args->bag.empty()) throw UsageError("map: --live and --bag exclude each other");
      if (args->inMemory) throw UsageError("map: --live and --in-memory exclude each other");
      if (!args->poses.empty()) throw UsageError("map: --live maps with the odometry; --poses is for a bag");
      if (sub->get_option("--duration")->count() > 0 && args->sim.duration <= 0)
        throw UsageError("map: --duration must be positive");
    }
    MapRunOptions o;
    o.out = args->out;
    o.commandLine = options.command;
    if (!args->resume.empty()) {
      if (args->live) throw UsageError("map: --resume: a live input cannot be read again (map the run's recording instead)");
      o.resume = true;
      o.out = args->resume;  // the folder may have moved since
    }
    if (!args->config.empty()) o.config = readPipelineYaml(args->config);
    applyRadiometryFlags(*args, *sub, o.config.radiometry);
    applyStoreFlags(*args, *sub, o.config.store);
    if (!args->site.empty()) chooseSite(*args, {}, o);  // its errors before the run
    std::filesystem::path simulated;  // the folder of the sequence simulated here
    if (!args->georef.empty()) o.georef = readGeoreference(args->georef);  // its errors before the run
    if (!args->exports.empty()) o.gisExports = parseGisFormats(args->exports, "--export");
    if (!o.georef && std::count(o.gisExports.begin(), o.gisExports.end(), GisFormat::Tiles3d))
      throw UsageError("map: --export 3dtiles needs --georef SITE.yaml (a tileset is placed on the globe)");
    o.poses = args->poses;
    o.truth = args->truth;
    o.snapshots = !args->noSnapshots;
    if (args->live) {
      LiveMapOptions live;
      if (sub->get_option("--duration")->count() > 0) live.duration = args->sim.duration;
      o.input = liveMapInput(args->rig, live);
    } else if (!args->bag.empty()) {
      o.bag = bagOrSequence(args->bag);
      o.rig = args->rig;
    } else {
      args->sim.rig = args->rig;
      const drivers::sim::SimOptions so = toSimOptions(args->sim);
      if (args->inMemory) {
        o.simulate = so;
        o.sceneSite = args->site.empty();
      } else {
        const std::filesystem::path dir = cachedSequence(*args, so);
        simulated = dir;
        o.bag = dir / "sequence.bag";
        o.rig = dir / "rig.yaml";
        if (o.truth.empty()) o.truth = dir;
      }
    }
    if (args->site.empty()) chooseSite(*args, simulated, o);
    // Live: Ctrl-C or SIGTERM from here on ends the run with all its outputs (no input before
    // the sensors are open: an empty map).
    std::optional<InterruptGuard> signals;
    if (o.input) signals.emplace();
    gpu::Context context(options.gpu);
    std::cerr << "map: device " << context.device().name << "\n";
    Progress progress;
    o.progress = [&](double f, double fps) { progress(f, fps); };
    o.warning = [](const std::string& line) { std::cerr << "map: warning: " << line << "\n"; };
    o.note = [](const std::string& line) { std::cerr << "map: " << line << "\n"; };
    std::optional<LiveProgress> liveProgress;
    if (o.input) {
      liveProgress.emplace();
      o.openProgress = [&](std::size_t frames, std::uint64_t scans) { (*liveProgress)(frames, scans); };
    }
    nlohmann::json summary = runMapping(context, o);
    liveProgress.reset();
    printSummary(summary, o.out);
    return 0;
  };
  return c;
}

}  // namespace thermomap::host

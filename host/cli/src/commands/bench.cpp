// thermomap bench: the end-to-end headless benchmark. Simulates a sequence in memory at a
// profile's sensor settings and times the pipeline alone (odometry, fusion, colouring, map; the
// simulator's rendering is not counted), then prints frames per second, the real-time factor
// and the per-stage CPU and GPU milliseconds.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <unistd.h>

#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "gpu/context.hpp"
#include "cli/commands.hpp"
#include "host/mapping_run.hpp"

namespace thermomap::host {
namespace {

// default: the paper's rig (Avia-like ~24k points per scan at 10 Hz, RGB 1280x1024 and thermal
// 640x512 at 10 Hz); highres: 1M points per scan and 3840x2160 RGB.
drivers::sim::SimOptions profileOptions(const std::string& profile, double duration) {
  drivers::sim::SimOptions o;
  o.duration = duration;
  // At rest for longer than the odometry's 1 s IMU initialisation, even in a short run.
  o.staticStart = std::clamp(duration / 3, 1.2, 1.5);
  if (profile == "highres") {
    o.rig.lidar.pointsPerSecond = 1e7;
    CameraModel& c = o.rig.rgb.model;
    const double s = 3840.0 / c.width;
    c = {3840, 2160, c.fx * s, c.fy * s, (3840 - 1) / 2.0, (2160 - 1) / 2.0, c.k1, c.k2, c.p1, c.p2, c.k3};
  } else if (profile != "default") {
    throw UsageError("--profile: expected default or highres, got '" + profile + "'");
  }
  return o;
}

}  // namespace

Command addBenchCommand(CLI::App& app, const GlobalOptions& options) {
  struct Args {
    std::string profile = "default", json, out, config;
    double duration = 10;
  };
  auto args = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("bench", "End-to-end headless benchmark of the mapping pipeline on a simulated sequence");
  c.app->add_option("--profile", args->profile, "default (paper's sensors) or highres (1M points, 3840x2160 RGB)")
      ->capture_default_str();
  c.app->add_option("--duration", args->duration, "Seconds of simulated data")->capture_default_str();
  c.app->add_option("--json", args->json, "Write the summary (summary.json's keys) to this file");
  c.app->add_option("--out", args->out, "Keep the run's outputs here (default: a temporary folder, removed)");
  c.app->add_option("--config", args->config, "Pipeline YAML, as for thermomap map (e.g. to time a setting against the default)");
  c.run = [args, &options] {
    MapRunOptions o;
    if (!args->config.empty()) o.config = readPipelineYaml(args->config);
    o.simulate = profileOptions(args->profile, args->duration);
    o.sceneSite = true;  // scored with the scene's emissivity zones, as `map` scores a simulation
    o.renderFirst = true;
    const bool keep = !args->out.empty();
    o.out = keep ? std::filesystem::path(args->out)
                 : std::filesystem::temp_directory_path() / ("thermomap-bench-" + std::to_string(::getpid()));
    o.snapshots = false;
    o.exports = keep;
    gpu::Context context(options.gpu);
    const nlohmann::json s = runMapping(context, o);
    if (!keep) std::filesystem::remove_all(o.out);
    const auto& r = o.simulate->rig;
    std::printf("thermomap bench, profile %s, device %s\n", args->profile.c_str(), context.device().name.c_str());
    std::printf("  sensors: LiDAR %.0f points/scan at %.0f Hz, RGB %dx%d, thermal %dx%d, cameras at %.0f Hz; %.0f s of data\n",
                r.lidar.pointsPerSecond / r.lidar.rateHz, r.lidar.rateHz, r.rgb.model.width, r.rgb.model.height,
                r.thermal.model.width, r.thermal.model.height, r.rgb.rateHz, s["data_seconds"].get<double>());
    std::printf("  %-22s %10.2f\n", "frames per second", s["frames_per_second"].get<double>());
    std::printf("  %-22s %10.2f\n", "scans per second", s["scans_per_second"].get<double>());
    std::printf("  %-22s %10.2f  (>1: faster than the sensors)\n", "real-time factor", s["realtime_factor"].get<double>());
    std::printf("  %-22s %10.2f  (before the first message, not in the rates above)\n", "setup seconds",
                s["setup_seconds"].get<double>());
    std::printf("  %-22s %10s %10s %8s\n", "stage", "cpu ms", "gpu ms", "calls");
    for (const auto& [name, t] : s["stages"].items())
      std::printf("  %-22s %10.2f %10.2f %8llu\n", name.c_str(), t["cpu_ms"].get<double>(), t["gpu_ms"].get<double>(),
                  static_cast<unsigned long long>(t["calls"].get<std::uint64_t>()));
    if (s.contains("accuracy")) {
      const auto& a = s["accuracy"];
      std::printf("  accuracy: ATE %.4f m, map RMS %.4f m, temperature within 1 K %.1f %% (apparent %.1f %%)\n",
                  a["ate_rmse_m"].is_null() ? -1.0 : a["ate_rmse_m"].get<double>(), a["map_rms_m"].get<double>(),
                  100 * a["temperature_within_1k"].get<double>(), 100 * a["apparent_within_1k"].get<double>());
    }
    if (!args->json.empty())
      writeFileAtomically(args->json, [&](std::ostream& out) { out << s.dump(2) << "\n"; });
    return 0;
  };
  return c;
}

}  // namespace thermomap::host

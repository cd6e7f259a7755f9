// thermomap simulate: a simulated handheld-rig sequence (ROS1 bag) with its ground truth.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"
#include "drivers/sim/recorder.hpp"
#include "drivers/sim/simulator.hpp"
#include "host/commands.hpp"

namespace thermomap::host {
namespace {

struct SimulateArgs {
  std::string scene = "plaza";
  std::string time = "11:46";
  double duration = 60;
  std::string lidar = "avia";
  std::uint64_t seed = 1;
  std::string out;
  std::string rig;
  bool noiseFree = false;
  double dropRate = 0;
  std::vector<std::string> outages;
};

drivers::sim::Outage parseOutage(const std::string& text) {
  const auto a = text.find(':'), b = text.rfind(':');
  const std::string name = text.substr(0, a);
  drivers::sim::Outage o;
  if (name == "imu") o.sensor = drivers::sim::Sensor::Imu;
  else if (name == "lidar") o.sensor = drivers::sim::Sensor::Lidar;
  else if (name == "rgb") o.sensor = drivers::sim::Sensor::Rgb;
  else if (name == "thermal") o.sensor = drivers::sim::Sensor::Thermal;
  else throw InputError("--outage: expected SENSOR:START:END with SENSOR imu|lidar|rgb|thermal, got '" + text + "'");
  try {
    if (a == std::string::npos || a == b) throw std::invalid_argument("");
    o.start = std::stod(text.substr(a + 1, b - a - 1));
    o.end = std::stod(text.substr(b + 1));
  } catch (const std::exception&) {
    throw InputError("--outage: expected SENSOR:START:END in seconds, got '" + text + "'");
  }
  return o;
}

}  // namespace

Command addSimulateCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  auto args = std::make_shared<SimulateArgs>();
  Command c;
  c.app = app.add_subcommand("simulate", "Simulate the handheld rig in a built-in scene: a ROS1 bag with ground truth");
  c.app->add_option("--scene", args->scene, "Scene: plaza, hall, or a scene description .yaml file")->capture_default_str();
  c.app->add_option("--time", args->time, "Local solar time of day, HH:MM")->capture_default_str();
  c.app->add_option("--duration", args->duration, "Seconds to record")->capture_default_str();
  c.app->add_option("--lidar", args->lidar, "LiDAR model: avia or spinning32")->capture_default_str();
  c.app->add_option("--seed", args->seed, "Random seed (the output is deterministic per seed)")->capture_default_str();
  c.app->add_option("--out", args->out, "Output directory")->required();
  c.app->add_option("--rig", args->rig, "Rig YAML to simulate instead of the default rig");
  c.app->add_flag("--noise-free", args->noiseFree, "No sensor noise, IMU bias or frame drops");
  c.app->add_option("--drop-rate", args->dropRate, "Probability that a camera frame is lost")->capture_default_str();
  c.app->add_option("--outage", args->outages, "SENSOR:START:END (seconds) with no data from SENSOR; repeatable");
  c.run = [args] {
    drivers::sim::SimOptions o;
    o.scene = args->scene;
    o.hour = drivers::sim::parseTimeOfDay(args->time);
    o.duration = args->duration;
    o.seed = args->seed;
    o.noiseFree = args->noiseFree;
    o.frameDropRate = args->dropRate;
    if (args->lidar != "avia" && args->lidar != "spinning32")
      throw InputError("--lidar: unknown model '" + args->lidar + "' (expected avia or spinning32)");
    o.rig = args->rig.empty() ? defaultRig(args->lidar == "avia" ? LidarModel::Avia : LidarModel::Spinning32)
                              : drivers::readRigYaml(args->rig);
    for (const std::string& text : args->outages) o.outages.push_back(parseOutage(text));

    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    const drivers::sim::Simulator sim(o);  // validates everything before any output
    std::cerr << "simulate: scene " << o.scene << " at " << args->time << ", " << o.duration << " s, "
              << lidarModelName(o.rig.lidar.model) << ", seed " << o.seed << "\n";
    std::cerr << "simulate: scene and temperature field ready (" << elapsed() << " s)\n";
    drivers::sim::writeSequence(sim, args->out, [&](double fraction, const std::string& note) {
      std::fprintf(stderr, "simulate: %5.1f%% %s (%.1f s)\n", 100.0 * fraction, note.c_str(), elapsed());
    });
    std::cerr << "simulate: wrote " << args->out << " in " << elapsed() << " s\n";
    return 0;
  };
  return c;
}

}  // namespace thermomap::host

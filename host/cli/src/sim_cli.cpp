#include "sim_cli.hpp"

#include "core/error.hpp"
#include "drivers/rig_yaml.hpp"

namespace thermomap::host {

void addSimOptions(CLI::App& app, SimArgs& args) {
  app.add_option("--scene", args.scene, "Scene: plaza, hall, plant, random:SEED (a generated yard), or a scene description .yaml file")->capture_default_str();
  app.add_option("--time", args.time, "Local solar time of day, HH:MM")->capture_default_str();
  app.add_option("--duration", args.duration, "Seconds to record")->capture_default_str();
  app.add_option("--lidar", args.lidar, "LiDAR model: avia or spinning32")->capture_default_str();
  app.add_option("--seed", args.seed, "Random seed (the output is deterministic per seed)")->capture_default_str();
  app.add_flag("--noise-free", args.noiseFree, "No sensor noise, IMU bias or frame drops");
  app.add_option("--drop-rate", args.dropRate, "Probability that a camera frame is lost")->capture_default_str();
  app.add_option("--static-start", args.staticStart,
                 "Seconds the rig rests before it eases into the walk (0: moving from the start)")
      ->capture_default_str();
  app.add_option("--motion", args.motion,
                 "Rig motion: walk (a smooth loop) or handheld (stops, turns in place, yaw bursts up to 180 deg/s, "
                 "tilts, gait and hand shake)")
      ->capture_default_str();
  app.add_option("--outage", args.outages, "SENSOR:START:END (seconds) with no data from SENSOR; repeatable");
}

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

drivers::sim::SimOptions toSimOptions(const SimArgs& args) {
  drivers::sim::SimOptions o;
  o.scene = args.scene;
  o.hour = drivers::sim::parseTimeOfDay(args.time);
  o.duration = args.duration;
  o.seed = args.seed;
  o.noiseFree = args.noiseFree;
  o.frameDropRate = args.dropRate;
  o.staticStart = args.staticStart;
  o.motion = drivers::sim::parseMotion(args.motion);
  if (args.lidar != "avia" && args.lidar != "spinning32")
    throw InputError("--lidar: unknown model '" + args.lidar + "' (expected avia or spinning32)");
  o.rig = args.rig.empty() ? defaultRig(args.lidar == "avia" ? LidarModel::Avia : LidarModel::Spinning32)
                           : drivers::readRigYaml(args.rig);
  for (const std::string& text : args.outages) o.outages.push_back(parseOutage(text));
  return o;
}

}  // namespace thermomap::host

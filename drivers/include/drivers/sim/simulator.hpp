#pragma once
// The simulated rig in a built-in scene: everything a real rig records, generated on demand
// and deterministic per seed, with the truth beside it. World frame W: gravity-aligned, origin
// and yaw at the first IMU pose (as an odometry's map frame); the scene lives in frame S and
// T_W_S() maps it into W. Times: seconds since the sequence start (double) for the truth,
// recorded stamps = startStamp + true time + the sensor's time offset (int64 ns).
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "core/rig.hpp"
#include "core/sensor_data.hpp"
#include "drivers/sim/environment.hpp"
#include "drivers/sim/scenes.hpp"
#include "drivers/sim/trajectory.hpp"

namespace thermomap::drivers::sim {

enum class Sensor { Imu, Lidar, Rgb, Thermal };

struct Outage {
  Sensor sensor = Sensor::Lidar;
  double start = 0, end = 0;  // seconds since the sequence start
};

// Changes whenever the same options render a different sequence (a new world model, sensor
// effect or file), so that a cached sequence of an older simulator is not reused.
inline constexpr int kSequenceVersion = 2;

struct SimOptions {
  std::string scene = "plaza";
  double hour = 11.0 + 46.0 / 60.0;  // local solar time of day
  double duration = 60.0;            // seconds
  std::uint64_t seed = 1;
  bool noiseFree = false;  // no sensor noise, no IMU bias, no frame drops
  Rig rig = defaultRig();
  Nanoseconds startStamp = 1'700'000'000LL * kNanosecondsPerSecond;
  std::vector<Outage> outages;
  double frameDropRate = 0.0;  // probability that a camera frame is lost
  // The rig rests for staticStart seconds (IMU initialisation needs a static start), then eases
  // into the walk over rampDuration seconds; staticStart = 0 walks from t = 0 (a moving start).
  double staticStart = 2.0;
  double rampDuration = 1.5;
  // walk: the scene's smooth ellipse; handheld: its route of stops, turns, bursts and tilts.
  Motion motion = Motion::Walk;
  // Throws InputError naming the option (duration, hour, frame_drop_rate, rig fields).
  void validate() const;
};

// "HH:MM" -> hours; throws InputError naming --time.
double parseTimeOfDay(const std::string& text);

class Simulator {
 public:
  explicit Simulator(SimOptions options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const SimOptions& options() const { return options_; }
  const Rig& rig() const { return options_.rig; }
  const SceneSetup& setup() const { return setup_; }
  const Environment& environment() const { return env_; }
  const Eigen::Isometry3d& T_W_S() const { return T_W_S_; }

  // Truth. stateS is in the scene frame; T_W_I in the world frame.
  TrajectoryState stateS(double t) const { return trajectory_->at(t); }
  Eigen::Isometry3d T_W_I(double t) const { return T_W_S_ * trajectory_->at(t).T_S_I; }
  Eigen::Vector3d velocityW(double t) const { return T_W_S_.linear() * trajectory_->at(t).velocity; }
  Eigen::Isometry3d T_S_sensor(Sensor sensor, double t) const;  // LiDAR or camera pose in S

  // Sensor streams. k indexes frames from 0; *Time(k) is the true capture time in seconds.
  const std::vector<ImuSample>& imu() const { return imu_; }
  int frameCount(Sensor sensor) const;
  double frameTime(Sensor sensor, int k) const;
  PointCloud lidarScan(int k) const;
  Image rgbFrame(int k) const;
  Image thermalFrame(int k) const;  // 16-bit counts: degC = rig.radiometry.toCelsius(count)
  // Whether thermal frame k came during a flat-field correction (rig.thermalEffects): it repeats
  // the last frame before the correction, bit for bit, with its own stamp, and the camera flags it.
  bool thermalFrozen(int k) const;
  // Noise-free 8-bit RGB levels (before rounding) of what a pixel whose ray meets `hit` shows;
  // sky for an invalid hit. The renderer uses it; tests use it to check projections.
  Eigen::Vector3d rgbLevels(const Hit& hit) const;
  // False when an outage or a random frame drop removes frame k of this sensor.
  bool delivered(Sensor sensor, int k) const;
  // Stamp as recorded: startStamp + true time + the sensor's offset.
  Nanoseconds recordedStamp(Sensor sensor, double t) const;

 private:
  Eigen::Vector3d rgbRadiance(const Hit& hit) const;  // linear, before exposure
  struct Cameras;
  struct ThermalEffects;
  SimOptions options_;
  SceneSetup setup_;
  Environment env_;
  double exposureGain_ = 0;
  std::unique_ptr<const Trajectory> trajectory_;
  Eigen::Isometry3d T_W_S_;
  std::vector<ImuSample> imu_;
  std::unique_ptr<Cameras> cameras_;
  std::unique_ptr<ThermalEffects> thermalEffects_;  // noise-free: none of them
};

}  // namespace thermomap::drivers::sim

#include "drivers/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "drivers/sim/lidar_pattern.hpp"
#include "drivers/sim/thermal_model.hpp"
#include "sim/camera_renderer.hpp"
#include "sim/lidar_returns.hpp"
#include "sim/noise.hpp"
#include "sim/parallel.hpp"
#include "sim/thermal_camera_effects.hpp"

namespace thermomap::drivers::sim {

namespace {

constexpr double kGravity = 9.81;

const RigCamera& camera(const Rig& rig, Sensor s) { return s == Sensor::Rgb ? rig.rgb : rig.thermal; }

double sensorRate(const Rig& rig, Sensor s) {
  switch (s) {
    case Sensor::Imu: return rig.imu.rateHz;
    case Sensor::Lidar: return rig.lidar.rateHz;
    case Sensor::Rgb: return rig.rgb.rateHz;
    case Sensor::Thermal: return rig.thermal.rateHz;
  }
  return 1;
}

// 255 * x^(1/2.2) for x in [0, 1], by table: std::pow per pixel and channel dominated the
// RGB rendering time. Linear interpolation on 4096 cells is within 0.02 levels except in the
// first cell, where the curve is steep; there it is computed exactly.
double gammaLevel(double x) {
  static const std::vector<double> table = [] {
    std::vector<double> t(4097);
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = 255.0 * std::pow(static_cast<double>(i) / 4096.0, 1.0 / 2.2);
    return t;
  }();
  x = std::clamp(x, 0.0, 1.0);
  const double f = x * 4096.0;
  if (f < 1.0) return 255.0 * std::pow(x, 1.0 / 2.2);
  const auto i = std::min(static_cast<std::size_t>(f), std::size_t{4095});
  const double a = f - static_cast<double>(i);
  return table[i] * (1 - a) + table[i + 1] * a;
}

}  // namespace

struct Simulator::ThermalEffects {
  ThermalEffectsModel model;
};

namespace {

// The thermal camera's corrections, drift and vignetting over the sequence's frames.
ThermalEffectsModel thermalEffectsOf(const Simulator& sim) {
  std::vector<double> times(static_cast<std::size_t>(sim.frameCount(Sensor::Thermal)));
  for (std::size_t k = 0; k < times.size(); ++k) times[k] = sim.frameTime(Sensor::Thermal, static_cast<int>(k));
  const SimOptions& o = sim.options();
  return ThermalEffectsModel(o.rig.thermalEffects, o.rig.thermal.model, o.seed, times, !o.noiseFree);
}

}  // namespace

struct Simulator::Cameras {
  CameraRenderer rgb, thermal;
};

void SimOptions::validate() const {
  if (!(std::isfinite(duration) && duration > 0 && duration <= 3600))
    throw InputError("simulate: duration must be in (0, 3600] seconds, got " + numberText(duration));
  if (!(std::isfinite(hour) && hour >= 0 && hour < 24))
    throw InputError("simulate: time of day must be in [00:00, 24:00), got " + numberText(hour) + " h");
  if (!(frameDropRate >= 0 && frameDropRate <= 1))
    throw InputError("simulate: frame_drop_rate must be in [0, 1], got " + numberText(frameDropRate));
  if (!(std::isfinite(staticStart) && staticStart >= 0 && staticStart <= 3600))
    throw InputError("simulate: static start must be in [0, 3600] seconds, got " + numberText(staticStart));
  if (!(std::isfinite(rampDuration) && rampDuration > 0 && rampDuration <= 60))
    throw InputError("simulate: ramp duration must be in (0, 60] seconds, got " + numberText(rampDuration));
  for (const Outage& o : outages)
    if (!(o.end > o.start)) throw InputError("simulate: outage end must be after its start");
  rig.validate();
}

double parseTimeOfDay(const std::string& text) {
  int h = -1, m = -1;
  char colon = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &h, &colon, &m, &extra) != 3 || colon != ':' || h < 0 || h > 23 || m < 0 ||
      m > 59)
    throw InputError("--time: expected HH:MM between 00:00 and 23:59, got '" + text + "'");
  return h + m / 60.0;
}

Simulator::Simulator(SimOptions options)
    : options_(std::move(options)), T_W_S_(Eigen::Isometry3d::Identity()) {
  options_.validate();
  setup_ = buildScene(options_.scene);
  trajectory_ = makeTrajectory(setup_.walk, options_.motion, options_.staticStart, options_.rampDuration);
  env_ = environmentAt(options_.hour);
  // Auto exposure saturates at night: the image goes dark and the gain makes it noisy.
  exposureGain_ = 1.0 / std::max(env_.skyLight + 0.7 * env_.sunIrradiance, 60.0);
  computeSurfaceField(setup_, options_.hour);

  // W: origin at the first IMU position, x along its heading, z up.
  const Eigen::Isometry3d T0 = trajectory_->at(0).T_S_I;
  const Eigen::Vector3d forward = T0.linear().col(0);
  Eigen::Isometry3d T_S_W = Eigen::Isometry3d::Identity();
  T_S_W.linear() = Eigen::AngleAxisd(std::atan2(forward.y(), forward.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_S_W.translation() = T0.translation();
  T_W_S_ = T_S_W.inverse();

  // IMU: exact derivatives, plus white noise and bias random walk (sequential, seeded).
  const RigImu& cfg = options_.rig.imu;
  const int n = frameCount(Sensor::Imu);
  std::mt19937_64 rng(noiseKey(options_.seed, 1, 0));
  std::normal_distribution<double> normal;
  auto gauss3 = [&] { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)); };
  const double dt = 1.0 / cfg.rateHz;
  const bool noisy = !options_.noiseFree;
  Eigen::Vector3d bg = noisy ? Eigen::Vector3d(gauss3() * 2e-3) : Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = noisy ? Eigen::Vector3d(gauss3() * 3e-2) : Eigen::Vector3d::Zero();
  imu_.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = frameTime(Sensor::Imu, k);
    const TrajectoryState s = trajectory_->at(t);
    ImuSample sample;
    sample.stamp = recordedStamp(Sensor::Imu, t);
    sample.gyro = s.omega + bg;
    sample.accel = s.T_S_I.linear().transpose() * (s.acceleration + Eigen::Vector3d(0, 0, kGravity)) + ba;
    if (noisy) {
      sample.gyro += gauss3() * (cfg.gyroNoise / std::sqrt(dt));
      sample.accel += gauss3() * (cfg.accelNoise / std::sqrt(dt));
      bg += gauss3() * (cfg.gyroBiasWalk * std::sqrt(dt));
      ba += gauss3() * (cfg.accelBiasWalk * std::sqrt(dt));
    }
    imu_.push_back(sample);
  }
  cameras_ = std::make_unique<Cameras>(Cameras{CameraRenderer(options_.rig.rgb.model), CameraRenderer(options_.rig.thermal.model)});
  thermalEffects_ = std::make_unique<ThermalEffects>(ThermalEffects{thermalEffectsOf(*this)});
}

Simulator::~Simulator() = default;

bool Simulator::thermalFrozen(int k) const { return thermalEffects_->model.frozen(k); }

int Simulator::frameCount(Sensor sensor) const {
  const double count = options_.duration * sensorRate(options_.rig, sensor);
  const int n = static_cast<int>(std::floor(count + 1e-9));
  return sensor == Sensor::Imu ? n + 1 : n;  // the IMU covers both ends
}

double Simulator::frameTime(Sensor sensor, int k) const {
  const auto ns = static_cast<Nanoseconds>(std::llround(k * 1e9 / sensorRate(options_.rig, sensor)));
  return toSeconds(ns);
}

Nanoseconds Simulator::recordedStamp(Sensor sensor, double t) const {
  Nanoseconds offset = 0;
  if (sensor == Sensor::Lidar) offset = options_.rig.lidar.timeOffset;
  if (sensor == Sensor::Rgb || sensor == Sensor::Thermal) offset = camera(options_.rig, sensor).timeOffset;
  return options_.startStamp + fromSeconds(t) + offset;
}

Eigen::Isometry3d Simulator::T_S_sensor(Sensor sensor, double t) const {
  const Eigen::Isometry3d T_S_I = trajectory_->at(t).T_S_I;
  if (sensor == Sensor::Imu) return T_S_I;
  const Eigen::Isometry3d T_S_L = T_S_I * options_.rig.lidar.T_I_L;
  if (sensor == Sensor::Lidar) return T_S_L;
  return T_S_L * camera(options_.rig, sensor).T_cam_L.inverse();
}

bool Simulator::delivered(Sensor sensor, int k) const {
  const double t = frameTime(sensor, k);
  for (const Outage& o : options_.outages)
    if (o.sensor == sensor && t >= o.start && t < o.end) return false;
  if (options_.noiseFree || options_.frameDropRate <= 0) return true;
  if (sensor != Sensor::Rgb && sensor != Sensor::Thermal) return true;
  return uniform01(noiseKey(options_.seed, 10 + static_cast<int>(sensor), static_cast<std::uint64_t>(k))) >=
         options_.frameDropRate;
}

PointCloud Simulator::lidarScan(int k) const {
  const RigLidar& cfg = options_.rig.lidar;
  const double t0 = frameTime(Sensor::Lidar, k);
  const std::vector<Beam> beams = lidarBeams(cfg, t0);
  struct Point {
    Eigen::Vector3f p;
    float intensity;
    std::uint32_t dt;
    bool valid;
  };
  std::vector<Point> points(beams.size());
  std::vector<BeamRay> rays(beams.size());
  const Scene& scene = setup_.scene;
  parallelFor(static_cast<int>(beams.size()), 1024, [&](int i) {
    const Beam& b = beams[static_cast<std::size_t>(i)];
    // The point's own time, rounded to the recorded nanoseconds so truth and stamp agree exactly.
    points[static_cast<std::size_t>(i)].dt = static_cast<std::uint32_t>(std::llround((b.t - t0) * 1e9));
    const Eigen::Isometry3d T_S_L = T_S_sensor(Sensor::Lidar, t0 + points[static_cast<std::size_t>(i)].dt * 1e-9);
    BeamRay& ray = rays[static_cast<std::size_t>(i)];
    ray.origin = T_S_L.translation();
    ray.dir = T_S_L.linear() * b.dir;
    ray.hit = scene.intersect(ray.origin, ray.dir, cfg.maxRange);
  });
  // Second pass: each beam's footprint is judged against its neighbours' hits.
  const LidarReturns returns(scene, cfg, options_.noiseFree, options_.seed, k);
  parallelFor(static_cast<int>(beams.size()), 1024, [&](int i) {
    const auto index = static_cast<std::size_t>(i);
    Point& out = points[index];
    const BeamReturn r = returns(rays, index, beamNeighbours(cfg, beams.size(), index));
    out.valid = r.returned();  // not from the sky, beyond range, grazing glass or below the threshold
    if (!out.valid) return;
    double range = r.range;
    if (!options_.noiseFree)
      range += cfg.rangeNoise * gaussApprox(noiseKey(options_.seed, 2, (static_cast<std::uint64_t>(k) << 24) + static_cast<std::uint64_t>(i)));
    out.p = (beams[index].dir * range).cast<float>();
    out.intensity = static_cast<float>(2.0 + 250.0 * r.reflection);
  });
  PointCloud cloud;
  cloud.stamp = recordedStamp(Sensor::Lidar, t0);
  const bool rings = cfg.model == LidarModel::Spinning32;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].valid) continue;
    cloud.points.push_back(points[i].p);
    cloud.intensity.push_back(points[i].intensity);
    cloud.timeOffset.push_back(points[i].dt);
    if (rings) cloud.ring.push_back(beams[i].ring);
  }
  return cloud;
}

Image Simulator::rgbFrame(int k) const {
  const RigCamera& cfg = options_.rig.rgb;
  const double t = frameTime(Sensor::Rgb, k);
  const CameraModel& cam = cfg.model;
  Image image(cam.width, cam.height, cfg.encoding, recordedStamp(Sensor::Rgb, t));
  const double sigma = options_.noiseFree ? 0.0 : cfg.noise * std::sqrt(std::max(1.0, 600.0 * exposureGain_));
  const bool bayer = cfg.encoding == PixelFormat::BayerRggb8;
  const std::uint64_t stream = streamKey(options_.seed, 100 + static_cast<std::uint64_t>(k));
  cameras_->rgb.render(setup_.scene, T_S_sensor(Sensor::Rgb, t), 1e4, [&](int x, int y, const Hit& hit) {
    const Eigen::Vector3d radiance = rgbRadiance(hit);
    const std::uint64_t index = static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(cam.width) + static_cast<std::uint64_t>(x);
    auto level = [&](int channel) {  // only the channels a pixel records (one for Bayer)
      double v = gammaLevel(exposureGain_ * radiance[channel]);
      if (sigma > 0) v += sigma * gaussApprox(indexKey(stream, index * 3 + static_cast<std::uint64_t>(channel)));
      return static_cast<std::uint8_t>(std::clamp(v + 0.5, 0.0, 255.0));  // round half up
    };
    if (bayer) {
      image.row<std::uint8_t>(y)[x] = level((y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2));
    } else {
      std::uint8_t* px = image.row<std::uint8_t>(y) + 3 * x;
      for (int c = 0; c < 3; ++c) px[c] = level(c);
    }
  });
  return image;
}

Eigen::Vector3d Simulator::rgbRadiance(const Hit& hit) const {
  if (!hit.valid()) return Eigen::Vector3d(0.55, 0.7, 1.0) * (1.5 * env_.skyLight);  // sky
  const Scene& scene = setup_.scene;
  const Surface& surface = scene.surfaces()[static_cast<std::size_t>(hit.surface)];
  const double light = env_.skyLight * (0.6 + 0.4 * hit.normal.z()) + scene.interpolate(hit, surface.sunlight);
  return scene.albedoAt(hit) * light;
}

Eigen::Vector3d Simulator::rgbLevels(const Hit& hit) const {
  const Eigen::Vector3d radiance = rgbRadiance(hit);
  Eigen::Vector3d levels;
  for (int c = 0; c < 3; ++c) levels[c] = gammaLevel(exposureGain_ * radiance[c]);
  return levels;
}

Image Simulator::thermalFrame(int k) const {
  const RigCamera& cfg = options_.rig.thermal;
  const double t = frameTime(Sensor::Thermal, k);
  const ThermalEffectsModel& effects = thermalEffects_->model;
  if (effects.frozen(k)) {  // the shutter is closed: the camera repeats its last image
    Image image = thermalFrame(effects.shownFrame(k));
    image.stamp = recordedStamp(Sensor::Thermal, t);
    return image;
  }
  const CameraModel& cam = cfg.model;
  const Scene& scene = setup_.scene;
  std::vector<float> apparent(static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height));
  cameras_->thermal.render(scene, T_S_sensor(Sensor::Thermal, t), 1e4, [&](int x, int y, const Hit& hit) {
    double value = env_.skyTemperature;
    if (hit.valid()) {
      const Surface& surface = scene.surfaces()[static_cast<std::size_t>(hit.surface)];
      value = apparentTemperature(scene.interpolate(hit, surface.temperature), scene.materialOf(hit).emissivity,
                                  env_.reflectedTemperature);
    }
    apparent[static_cast<std::size_t>(y * cam.width + x)] = static_cast<float>(value);
  });
  // Optical blur: separable Gaussian, edges clamped.
  if (cfg.blurSigmaPx > 0) {
    const int r = static_cast<int>(std::ceil(3 * cfg.blurSigmaPx));
    std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += (w[static_cast<std::size_t>(i + r)] = std::exp(-0.5 * i * i / (cfg.blurSigmaPx * cfg.blurSigmaPx)));
    for (double& v : w) v /= sum;
    std::vector<float> tmp(apparent.size());
    for (int pass = 0; pass < 2; ++pass) {
      const std::vector<float>& src = pass == 0 ? apparent : tmp;
      std::vector<float>& dst = pass == 0 ? tmp : apparent;
      parallelFor(cam.height, 16, [&](int y) {
        for (int x = 0; x < cam.width; ++x) {
          double acc = 0;
          for (int i = -r; i <= r; ++i) {
            const int xx = pass == 0 ? std::clamp(x + i, 0, cam.width - 1) : x;
            const int yy = pass == 1 ? std::clamp(y + i, 0, cam.height - 1) : y;
            acc += w[static_cast<std::size_t>(i + r)] * static_cast<double>(src[static_cast<std::size_t>(yy * cam.width + xx)]);
          }
          dst[static_cast<std::size_t>(y * cam.width + x)] = static_cast<float>(acc);
        }
      });
    }
  }
  Image image(cam.width, cam.height, PixelFormat::Gray16, recordedStamp(Sensor::Thermal, t));
  const double netd = options_.noiseFree ? 0.0 : cfg.noise;
  const std::uint64_t stream = streamKey(options_.seed, 1000000 + static_cast<std::uint64_t>(k));
  const ThermalRadiometry& radiometry = options_.rig.radiometry;
  const double drift = effects.offsetK(t);
  parallelFor(cam.height, 16, [&](int y) {
    std::uint16_t* row = image.row<std::uint16_t>(y);
    for (int x = 0; x < cam.width; ++x) {
      const std::size_t index = static_cast<std::size_t>(y * cam.width + x);
      double v = static_cast<double>(apparent[index]) + drift + effects.vignettingK(x, y);
      if (netd > 0) v += netd * gaussApprox(indexKey(stream, index));
      row[x] = static_cast<std::uint16_t>(std::clamp(std::llround(radiometry.toCount(v)), 0LL, 65535LL));
    }
  });
  return image;
}

}  // namespace thermomap::drivers::sim

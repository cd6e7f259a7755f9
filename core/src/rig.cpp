#include "core/rig.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace thermomap {

const char* lidarModelName(LidarModel model) {
  return model == LidarModel::Avia ? "avia" : "spinning32";
}

namespace {

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw InputError("rig: " + field + " " + why);
}

void requirePositive(double value, const std::string& field) {
  require(std::isfinite(value) && value > 0, field, "must be positive, got " + std::to_string(value));
}

void requireNonNegative(double value, const std::string& field) {
  require(std::isfinite(value) && value >= 0, field, "must be >= 0, got " + std::to_string(value));
}

void requireRigid(const Eigen::Isometry3d& T, const std::string& field) {
  const Eigen::Matrix3d R = T.linear();
  require(T.matrix().allFinite(), field, "must be finite");
  require((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0, field,
          "must be a rigid transform (orthonormal rotation, det +1)");
}

void validateCamera(const RigCamera& c, const std::string& name) {
  require(c.model.width > 0, name + ".image_width", "must be positive, got " + std::to_string(c.model.width));
  require(c.model.height > 0, name + ".image_height", "must be positive, got " + std::to_string(c.model.height));
  require(std::isfinite(c.model.fx) && c.model.fx > 0 && std::isfinite(c.model.fy) && c.model.fy > 0,
          name + ".camera_matrix", "needs positive focal lengths");
  try {
    c.model.validate();
  } catch (const InputError& e) {
    throw InputError("rig: " + name + ": " + e.what());
  }
  requirePositive(c.rateHz, name + ".rate_hz");
  requireNonNegative(c.noise, name + ".noise");
  requireNonNegative(c.blurSigmaPx, name + ".blur_sigma_px");
  require(!c.imageTopic.empty(), name + ".image_topic", "must not be empty");
  require(!c.infoTopic.empty(), name + ".info_topic", "must not be empty");
}

void validateThermalEffects(const ThermalCameraEffects& e) {
  requireNonNegative(e.driftK, "thermal.effects.drift_k");
  requireNonNegative(e.vignettingK, "thermal.effects.vignetting_k");
  requireNonNegative(e.ffcMaxIntervalS, "thermal.effects.ffc_max_interval_s");
  if (e.ffcMaxIntervalS == 0) return;  // no corrections
  requirePositive(e.ffcDurationS, "thermal.effects.ffc_duration_s");
  // A correction ends before the next begins, so a frozen frame repeats a live one.
  require(std::isfinite(e.ffcMinIntervalS) && e.ffcMinIntervalS > e.ffcDurationS, "thermal.effects.ffc_min_interval_s",
          "must exceed ffc_duration_s (" + std::to_string(e.ffcDurationS) + "), got " + std::to_string(e.ffcMinIntervalS));
  require(e.ffcMaxIntervalS >= e.ffcMinIntervalS, "thermal.effects.ffc_max_interval_s",
          "must be 0 (no corrections) or at least ffc_min_interval_s (" + std::to_string(e.ffcMinIntervalS) + "), got " +
              std::to_string(e.ffcMaxIntervalS));
}

void validateReturns(const LidarReturnSettings& r) {
  requireNonNegative(r.detectionRangeM, "lidar.returns.detection_range_m");
  require(std::isfinite(r.beamDivergenceDeg) && r.beamDivergenceDeg >= 0 && r.beamDivergenceDeg <= 5,
          "lidar.returns.beam_divergence_deg", "must be in [0, 5], got " + std::to_string(r.beamDivergenceDeg));
  require(std::isfinite(r.mixedProbability) && r.mixedProbability >= 0 && r.mixedProbability <= 1,
          "lidar.returns.mixed_pixel_probability", "must be in [0, 1], got " + std::to_string(r.mixedProbability));
  requirePositive(r.mixedMinSeparationM, "lidar.returns.mixed_pixel_min_separation_m");
}

}  // namespace

void Rig::validate() const {
  requirePositive(imu.rateHz, "imu.rate_hz");
  requireNonNegative(imu.gyroNoise, "imu.gyroscope_noise_density");
  requireNonNegative(imu.accelNoise, "imu.accelerometer_noise_density");
  requireNonNegative(imu.gyroBiasWalk, "imu.gyroscope_random_walk");
  requireNonNegative(imu.accelBiasWalk, "imu.accelerometer_random_walk");
  require(!imu.topic.empty(), "imu.topic", "must not be empty");
  requirePositive(lidar.rateHz, "lidar.rate_hz");
  requirePositive(lidar.pointsPerSecond, "lidar.points_per_second");
  requireNonNegative(lidar.rangeNoise, "lidar.range_noise");
  requirePositive(lidar.maxRange, "lidar.max_range");
  require(!lidar.topic.empty(), "lidar.topic", "must not be empty");
  requireRigid(lidar.T_I_L, "lidar.T_I_L");
  validateReturns(lidar.returns);
  validateCamera(rgb, "rgb");
  validateCamera(thermal, "thermal");
  require(rgb.encoding == PixelFormat::Rgb8 || rgb.encoding == PixelFormat::BayerRggb8, "rgb.encoding",
          "must be rgb8 or bayer_rggb8");
  require(thermal.encoding == PixelFormat::Gray16, "thermal.encoding", "must be mono16");
  requireRigid(rgb.T_cam_L, "rgb.T_C_L");
  requireRigid(thermal.T_cam_L, "thermal.T_T_L");
  require(std::isfinite(radiometry.gain) && radiometry.gain > 0, "thermal.radiometry.gain", "must be positive");
  require(std::isfinite(radiometry.offset), "thermal.radiometry.offset", "must be finite");
  validateThermalEffects(thermalEffects);
}

namespace {

// Camera axes (z forward, x right, y down) from LiDAR axes (x forward, y left, z up), with a
// small mounting error so calibration has something to find.
Eigen::Isometry3d cameraFromLidar(const Eigen::Vector3d& t_L_C, double yawDeg, double pitchDeg, double rollDeg) {
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const double d = M_PI / 180.0;
  const Eigen::Matrix3d mount = (Eigen::AngleAxisd(yawDeg * d, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(pitchDeg * d, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(rollDeg * d, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
  Eigen::Isometry3d T_C_L = Eigen::Isometry3d::Identity();
  T_C_L.linear() = mount * axes;
  T_C_L.translation() = -T_C_L.linear() * t_L_C;  // camera centre at t_L_C in the LiDAR frame
  return T_C_L;
}

}  // namespace

Rig defaultRig(LidarModel model) {
  Rig rig;
  rig.lidar.model = model;
  if (model == LidarModel::Spinning32) {
    rig.lidar.topic = "/points_raw";
    rig.lidar.pointsPerSecond = 576000.0;  // 32 beams x 1800 columns x 10 Hz
    rig.lidar.returns.detectionRangeM = 50.0;  // an OS1-32: 40 m for 10 % at 90 % detection
    rig.lidar.returns.beamDivergenceDeg = 0.2;
  }
  rig.lidar.T_I_L.translation() = Eigen::Vector3d(0.04, 0.0, 0.07);
  rig.lidar.T_I_L.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix();

  rig.rgb.model = {1280, 1024, 900.0, 900.0, 639.5, 511.5, -0.12, 0.05, 4e-4, -3e-4, 0.0};
  rig.rgb.imageTopic = "/camera/rgb/image_raw";
  rig.rgb.infoTopic = "/camera/rgb/camera_info";
  rig.rgb.frameId = "camera_rgb";
  rig.rgb.encoding = PixelFormat::BayerRggb8;
  rig.rgb.noise = 1.5;
  rig.rgb.T_cam_L = cameraFromLidar({0.02, 0.06, -0.05}, 0.4, -0.6, 0.3);

  rig.thermal.model = {640, 512, 560.0, 560.0, 319.5, 255.5, -0.18, 0.08, -2e-4, 5e-4, 0.0};
  rig.thermal.imageTopic = "/camera/thermal/image_raw";
  rig.thermal.infoTopic = "/camera/thermal/camera_info";
  rig.thermal.frameId = "camera_thermal";
  rig.thermal.encoding = PixelFormat::Gray16;
  rig.thermal.noise = 0.05;  // NETD
  rig.thermal.blurSigmaPx = 0.7;
  rig.thermal.T_cam_L = cameraFromLidar({0.02, -0.06, -0.05}, -0.5, 0.4, -0.2);
  return rig;
}

}  // namespace thermomap

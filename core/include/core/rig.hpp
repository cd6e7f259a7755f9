#pragma once
// The sensor rig as plain data: what each sensor is, where it sits (T_A_B maps frame B to A),
// its clock offset, noise and topics. drivers/ reads and writes it as rig YAML; the simulator
// renders with it and the mapper calibrates with it. Defaults are the simulated handheld rig.
#include <Eigen/Geometry>
#include <string>

#include "core/camera_model.hpp"
#include "core/image.hpp"
#include "core/time.hpp"

namespace thermomap {

enum class LidarModel { Avia, Spinning32 };
const char* lidarModelName(LidarModel model);  // "avia", "spinning32"

struct RigImu {
  std::string topic = "/imu/data";
  std::string frameId = "imu";
  double rateHz = 200.0;
  // Continuous-time densities (Kalibr convention).
  double gyroNoise = 1.7e-4;      // rad/s/sqrt(Hz)
  double accelNoise = 2.0e-3;     // m/s^2/sqrt(Hz)
  double gyroBiasWalk = 2.0e-5;   // rad/s^2/sqrt(Hz)
  double accelBiasWalk = 3.0e-3;  // m/s^3/sqrt(Hz)
};

// A live Ouster sensor for `thermomap record --rig` (rig YAML lidar.ouster); empty metadata:
// recorded data only.
struct RigOuster {
  std::string metadata;                 // sensor metadata JSON; relative: to the rig file's folder
  std::string bindAddress = "0.0.0.0";  // IPv4 address the UDP ports are bound on
  int lidarPort = -1, imuPort = -1;     // -1: the metadata's udp_port_lidar, udp_port_imu
};

// How the simulated LiDAR's echoes are detected and merged (rig YAML lidar.returns); the
// simulator turns dropout and mixed pixels off in noise-free runs. Echo power is taken as
// reflectance x cos(incidence) / range^2, summed over the beam's footprint.
struct LidarReturnSettings {
  double detectionRangeM = 190.0;    // half the echoes of a 10 % target at normal incidence detected here; 0: all
  double beamDivergenceDeg = 0.25;   // full angle of the footprint; 0: a thin ray, no mixed pixels
  double mixedProbability = 0.0;     // share of footprints on a depth edge that return one range in between
  double mixedMinSeparationM = 0.3;  // surfaces nearer than this in depth make no edge
};

struct RigLidar {
  LidarModel model = LidarModel::Avia;
  std::string topic = "/livox/lidar";
  std::string frameId = "lidar";
  double rateHz = 10.0;
  double pointsPerSecond = 240000.0;  // Avia; the spinning model fires 32 beams per column
  double rangeNoise = 0.02;           // m, 1 sigma
  double maxRange = 200.0;            // m
  Nanoseconds timeOffset = 0;         // recorded stamp = true time + timeOffset
  Eigen::Isometry3d T_I_L = Eigen::Isometry3d::Identity();
  RigOuster ouster;
  LidarReturnSettings returns;
};

struct RigCamera {
  CameraModel model;
  std::string imageTopic;
  std::string infoTopic;
  std::string frameId;
  PixelFormat encoding = PixelFormat::Rgb8;
  double rateHz = 10.0;
  Nanoseconds timeOffset = 0;  // recorded stamp = true time + timeOffset
  double noise = 0.0;          // RGB: read noise in 8-bit levels; thermal: NETD in K
  double blurSigmaPx = 0.0;    // Gaussian optical blur
  Eigen::Isometry3d T_cam_L = Eigen::Isometry3d::Identity();  // LiDAR -> this camera
  // Live source for `thermomap record`, "aravis:ADDRESS_OR_SERIAL"; empty: recorded data only.
  std::string device;
};

// Radiometric thermal counts: degrees C = gain * count + offset (apparent temperature, i.e.
// before emissivity correction).
struct ThermalRadiometry {
  double gain = 0.01;
  double offset = -273.15;
  double toCelsius(double count) const { return gain * count + offset; }
  double toCount(double celsius) const { return (celsius - offset) / gain; }
};

// What the simulated thermal camera does besides its NETD (RigCamera::noise), as uncooled cores
// do: a flat-field correction now and then (the shutter closes, the image freezes and the camera
// flags it), an offset that drifts between corrections, and a fixed radial fall-off. The mapper
// does not use these; 0 turns each off.
struct ThermalCameraEffects {
  double ffcMinIntervalS = 30.0, ffcMaxIntervalS = 180.0;  // between corrections, drawn per seed; max 0: none
  double ffcDurationS = 0.3;  // how long the image stays frozen
  double driftK = 0.2;        // the offset reaches at most this before a correction resets it to 0
  double vignettingK = 0.2;   // this much colder at the corner farthest from the principal point
};

struct Rig {
  RigImu imu;
  RigLidar lidar;
  RigCamera rgb;      // T_cam_L is T_C_L
  RigCamera thermal;  // T_cam_L is T_T_L
  ThermalRadiometry radiometry;
  ThermalCameraEffects thermalEffects;  // the simulator's (rig YAML thermal.effects)

  // Throws InputError naming the field ("rgb.image_width", "imu.rate_hz") when a setting is
  // impossible: zero size, non-positive rate, negative noise, non-rigid extrinsic.
  void validate() const;
};

// The simulated handheld rig (Avia or 32-beam LiDAR, 1280x1024 Bayer RGB, 640x512 thermal).
Rig defaultRig(LidarModel lidar = LidarModel::Avia);

}  // namespace thermomap

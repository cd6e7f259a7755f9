#pragma once
// Cloud/image pairs from the simulator for the LiDAR-camera calibration tests and benchmark:
// LiDAR scans within `window` seconds of a camera frame, each point moved into the LiDAR frame at
// the image time with the true trajectory (what an odometry's deskewing and accumulation give).
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "drivers/sim/simulator.hpp"
#include "estimator/calib/lidar_camera.hpp"

namespace thermomap::test {

inline estimator::LidarCameraView simulatedView(const drivers::sim::Simulator& sim, drivers::sim::Sensor camera,
                                                int frame, double window) {
  using drivers::sim::Sensor;
  estimator::LidarCameraView view;
  const double tc = sim.frameTime(camera, frame);
  const Eigen::Isometry3d T_Lc_S = sim.T_S_sensor(Sensor::Lidar, tc).inverse();
  for (int k = 0; k < sim.frameCount(Sensor::Lidar); ++k) {
    const double t0 = sim.frameTime(Sensor::Lidar, k);
    if (t0 < tc - window || t0 > tc + window) continue;
    const PointCloud scan = sim.lidarScan(k);
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const double t = t0 + double(scan.timeOffset[i]) * 1e-9;
      const Eigen::Vector3d p = T_Lc_S * (sim.T_S_sensor(Sensor::Lidar, t) * scan.points[i].cast<double>());
      view.cloud.push_back(p.cast<float>());
      view.intensity.push_back(scan.intensity[i]);
    }
  }
  view.image = camera == Sensor::Rgb ? sim.rgbFrame(frame) : sim.thermalFrame(frame);
  return view;
}

// T perturbed by exactly `deg` degrees and `metres` in random directions (left, camera frame).
inline Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, double deg, double metres, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
  P.linear() = Eigen::AngleAxisd(deg * M_PI / 180, axis).toRotationMatrix();
  P.translation() = metres * dir;
  return P * T;
}

inline double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.linear() * b.linear().transpose())).angle() * 180 / M_PI;
}
// Error of the LiDAR-to-camera translation: where the camera centre sits in the LiDAR frame.
inline double translationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse().translation() - b.inverse().translation()).norm();
}

}  // namespace thermomap::test

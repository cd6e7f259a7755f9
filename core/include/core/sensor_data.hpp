#pragma once
// What the sources deliver: IMU samples and LiDAR scans with a time per point.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/time.hpp"

namespace thermomap {

struct ImuSample {
  Nanoseconds stamp = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, IMU frame
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // specific force, m/s^2, IMU frame
};

// One LiDAR scan in the LiDAR frame, structure of arrays. Per-point times are offsets from the
// scan start `stamp`; `intensity`, `timeOffset` and `ring` have one entry per point (ring may be
// empty for non-repetitive scanners).
struct PointCloud {
  Nanoseconds stamp = 0;
  std::vector<Eigen::Vector3f> points;
  std::vector<float> intensity;
  std::vector<std::uint32_t> timeOffset;  // ns from stamp
  std::vector<std::uint16_t> ring;

  std::size_t size() const { return points.size(); }
  Nanoseconds endStamp() const;  // stamp + the largest time offset
};

}  // namespace thermomap

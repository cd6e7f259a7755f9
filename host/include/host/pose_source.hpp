#pragma once
// Where the mapper's poses come from: the LiDAR-inertial odometry (estimator/), or a given
// trajectory (a TUM file: ground truth, or poses from another SLAM system). Either way the
// mapper feeds IMU samples and scans in time order and gets back scans deskewed into the world
// frame, plus the IMU pose at any time inside the processed window (for camera stamps).
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.hpp"
#include "core/sensor_data.hpp"
#include "core/trajectory.hpp"

namespace thermomap::host {

struct PosedScan {
  Nanoseconds stamp = 0;  // scan end: the time of T_W_I
  Eigen::Isometry3d T_W_I = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> pointsW;  // deskewed, world frame
  bool degenerate = false;
  double cpuMs = 0;  // time the source spent on this scan
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual void addImu(const ImuSample& sample) = 0;
  virtual void addScan(const PointCloud& scan) = 0;  // LiDAR frame, stamps on the IMU clock
  virtual std::optional<PosedScan> next() = 0;       // the next scan that can be posed
  virtual std::optional<Eigen::Isometry3d> poseAt(Nanoseconds t) const = 0;  // T_W_I
  virtual Nanoseconds coveredUntil() const = 0;  // poseAt answers up to here
  virtual std::map<std::string, std::uint64_t> skipped() const = 0;
  virtual std::string name() const = 0;
  // R_G_W: the rotation that turns the source's world frame upright, by its gravity estimate
  // (the odometry's; identity for a given trajectory, whose frame is taken as it is).
  virtual Eigen::Matrix3d levelling() const { return Eigen::Matrix3d::Identity(); }
};

// Poses interpolated from `T_W_I`; each point is moved with the pose at its own time.
std::unique_ptr<PoseSource> makeGivenPoses(Trajectory T_W_I, const Rig& rig);

}  // namespace thermomap::host

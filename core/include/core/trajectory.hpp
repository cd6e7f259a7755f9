#pragma once
// A time-stamped pose sequence (T_W_I), as TUM text files hold it: one line per pose,
// "stamp tx ty tz qx qy qz qw" (stamp in seconds), '#' comments. Poses between samples are
// interpolated (linear translation, slerp rotation); outside the span there is none.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <vector>

#include "core/time.hpp"

namespace thermomap {

struct StampedPose {
  Nanoseconds stamp = 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
};

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<StampedPose> poses);  // sorts by stamp; duplicates keep the first

  // Throws InputError naming the file and line when a line is not 8 numbers or a quaternion is zero.
  static Trajectory readTum(const std::filesystem::path& path);
  void writeTum(const std::filesystem::path& path) const;  // atomic

  const std::vector<StampedPose>& poses() const { return poses_; }
  bool empty() const { return poses_.empty(); }
  std::size_t size() const { return poses_.size(); }
  void append(Nanoseconds stamp, const Eigen::Isometry3d& T);  // stamp after the last one

  std::optional<Eigen::Isometry3d> at(Nanoseconds t) const;
  double pathLength() const;

 private:
  std::vector<StampedPose> poses_;
};

Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s);

}  // namespace thermomap

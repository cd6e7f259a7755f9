#pragma once
// Thermal-to-visible extrinsic T_thermal_visible, either composed from the two LiDAR-camera
// extrinsics or by a stereo calibration (cv::stereoCalibrate, intrinsics fixed) on synchronised
// views of a target both cameras see (a heated chessboard or circle grid; 16-bit thermal images
// are normalised and circle grids tried with inverted contrast, as for the intrinsics).
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "core/camera_model.hpp"
#include "estimator/calib/intrinsics.hpp"

namespace thermomap::estimator {

// T_T_C = T_T_L * T_C_L^-1.
Eigen::Isometry3d thermalFromVisible(const Eigen::Isometry3d& T_thermal_lidar, const Eigen::Isometry3d& T_visible_lidar);

struct StereoResult {
  Eigen::Isometry3d T_thermal_visible = Eigen::Isometry3d::Identity();
  double rms = 0;                     // px, over both cameras' points
  std::vector<std::string> used;      // thermal image files of the pairs where both found the target
  std::vector<std::string> notFound;  // "thermal.png / visible.png" pairs without a detection in either
};

// Pairs by position in the two lists. Throws InputError when a file cannot be read, an image's
// size differs from its camera, the lists differ in length, or fewer than 3 pairs show the target.
StereoResult calibrateThermalVisibleStereo(const std::vector<std::filesystem::path>& thermalImages,
                                           const std::vector<std::filesystem::path>& visibleImages,
                                           const CameraModel& thermal, const CameraModel& visible,
                                           const IntrinsicsOptions& target);

}  // namespace thermomap::estimator

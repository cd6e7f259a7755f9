#pragma once
// Target-based LiDAR-camera extrinsics (the baseline the targetless method is judged against):
// a planar chessboard on a plain rectangular board. In the image, cv::findChessboardCorners with
// sub-pixel refinement; in the cloud, the board plane by RANSAC among the points that project
// near the detected pattern under the initial extrinsic, and its outline (a rectangle of the
// known size fitted in the plane) gives where the inner corners lie in the LiDAR frame. The
// extrinsic is the PnP solution over the 3D-2D corner pairs of all boards of all views together.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/camera_model.hpp"
#include "estimator/calib/lidar_camera.hpp"

namespace thermomap::estimator {

// The pattern is centred on the board; board x runs along `width` and the `cols` squares.
struct ChessboardTarget {
  int cols = 8, rows = 6;        // squares (inner corners: cols-1 x rows-1)
  double square = 0.1;           // m
  double width = 1.0, height = 0.8;  // board outline, m
  double planeThreshold = 0.03;  // m, RANSAC inlier distance
  double sizeTolerance = 0.07;   // m: a fitted outline further off the known size is rejected
  int minBoardPoints = 300;      // LiDAR points on the board
  int maxBoardsPerImage = 4;
};

// One board detection (or one view without any).
struct TargetViewResult {
  int view = 0;
  bool imageFound = false, lidarFound = false;
  std::string why;                    // when not used
  Eigen::Vector3d boardCentre_L = Eigen::Vector3d::Zero(), boardNormal_L = Eigen::Vector3d::Zero();
  int planePoints = 0;
};

struct TargetCalibrationResult {
  Eigen::Isometry3d T_camera_lidar = Eigen::Isometry3d::Identity();
  double rmsPx = 0;          // reprojection of the LiDAR-derived corners, over all used views
  int usedViews = 0, corners = 0;  // board detections whose corners agree with the solution
  std::vector<TargetViewResult> views;
};

// Inner corner positions in the board frame (origin at the board centre, z along the normal).
std::vector<Eigen::Vector3d> chessboardCorners(const ChessboardTarget& target);

// Throws InputError when no view gives the board in both the image and the cloud.
TargetCalibrationResult calibrateLidarCameraTarget(const std::vector<LidarCameraView>& views, const CameraModel& camera,
                                                   const Eigen::Isometry3d& T_camera_lidar_init,
                                                   const ChessboardTarget& target, bool thermal);

}  // namespace thermomap::estimator

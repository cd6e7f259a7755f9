// The target-based LiDAR-camera baseline on the simulator: the plaza with three chessboard
// boards ahead of the walk (test_lidar_camera_target.hpp), three visible frames, from a start
// 3 deg / 10 cm off. The board corners and the boards' planes and outlines in the cloud give the
// true extrinsic back; a scene without boards is a clear error, not a guess.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "estimator/test_lidar_camera_target.hpp"
#include "estimator/test_lidar_camera_views.hpp"

namespace thermomap::estimator {
namespace {

using drivers::sim::Sensor;

TEST(ChessboardTarget, InnerCornersAreCentredOnTheBoardInRowMajorOrder) {
  const ChessboardTarget t;  // 8 x 6 squares of 0.1 m
  const auto c = chessboardCorners(t);
  ASSERT_EQ(c.size(), 35u);
  EXPECT_NEAR(c.front().x(), -0.3, 1e-12);
  EXPECT_NEAR(c.front().y(), -0.2, 1e-12);
  EXPECT_NEAR(c[1].x() - c[0].x(), 0.1, 1e-12);  // along a row first, like cv::findChessboardCorners
  EXPECT_NEAR(c.back().x(), 0.3, 1e-12);
  EXPECT_NEAR(c.back().y(), 0.2, 1e-12);
}

TEST(TargetBasedCalibration, PlazaBoardsGiveTheVisibleExtrinsic) {
  drivers::sim::SimOptions so;
  so.scene = test::boardScene("plaza");
  so.duration = 6;
  const drivers::sim::Simulator sim(so);
  const RigCamera& cam = sim.rig().rgb;
  std::vector<LidarCameraView> views;
  for (int frame : {10, 30, 50}) views.push_back(test::simulatedView(sim, Sensor::Rgb, frame, 0.5));
  const Eigen::Isometry3d init = test::perturbed(cam.T_cam_L, 3.0, 0.10, 1);
  const TargetCalibrationResult r = calibrateLidarCameraTarget(views, cam.model, init, {}, false);
  const double rot = test::rotationErrorDeg(r.T_camera_lidar, cam.T_cam_L);
  const double trans = test::translationError(r.T_camera_lidar, cam.T_cam_L);
  std::cout << "target-based, plaza visible: " << rot << " deg, " << trans * 100 << " cm, corner RMS " << r.rmsPx
            << " px, " << r.usedViews << " boards\n";
  // Measured: 0.095 deg, 0.50 cm, 0.93 px, 5 boards in 3 frames.
  EXPECT_GE(r.usedViews, 4);
  EXPECT_EQ(r.corners, 35 * r.usedViews);
  EXPECT_LT(rot, 0.15);
  EXPECT_LT(trans, 0.01);
  EXPECT_LT(r.rmsPx, 1.5);

  // Without boards: no view gives a board, and that is an error naming the cause.
  drivers::sim::SimOptions plain = so;
  plain.scene = "plaza";
  plain.duration = 2;
  const drivers::sim::Simulator bare(plain);
  try {
    calibrateLidarCameraTarget({test::simulatedView(bare, Sensor::Rgb, 10, 0.5)}, cam.model, init, {}, false);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no board"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace thermomap::estimator

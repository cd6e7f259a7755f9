// Thermal-visible alignment: composed from two LiDAR-camera extrinsics, and by stereo calibration
// on rendered synchronised views of a heated chessboard (8-bit visible, 16-bit thermal with the
// contrast inverted: heated squares are bright) against the relative pose that rendered them.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/rig.hpp"
#include "estimator/calib/thermal_visible.hpp"

namespace thermomap::estimator {
namespace {

namespace fs = std::filesystem;

// A chessboard view (cols x rows inner corners, `square` metres) by camera K at board pose R, t.
cv::Mat renderBoard(const CameraModel& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, int cols, int rows,
                    double square, bool thermal) {
  const double pxPerMetre = 2000;
  const int margin = 1;
  const int w = int((cols + 1 + 2 * margin) * square * pxPerMetre), h = int((rows + 1 + 2 * margin) * square * pxPerMetre);
  cv::Mat board(h, w, CV_16U, cv::Scalar(thermal ? 22000 : 255 * 200));
  for (int r = 0; r < rows + 1; ++r)
    for (int q = 0; q < cols + 1; ++q)
      if ((r + q) % 2 == 0)
        cv::rectangle(board, cv::Rect(int((q + margin) * square * pxPerMetre), int((r + margin) * square * pxPerMetre),
                                      int(square * pxPerMetre), int(square * pxPerMetre)),
                      cv::Scalar(thermal ? 30000 : 255 * 30), -1);
  // Inner corner (0,0) is at board pixel (margin+1)*square: board point = pixel / s - (margin+1)*square.
  const double o = (margin + 1) * square;
  const cv::Matx33d toPlane(1 / pxPerMetre, 0, -o, 0, 1 / pxPerMetre, -o, 0, 0, 1);
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Matx33d H = K * cv::Matx33d(R(0, 0), R(0, 1), t(0), R(1, 0), R(1, 1), t(1), R(2, 0), R(2, 1), t(2)) * toPlane;
  cv::Mat view;
  cv::warpPerspective(board, view, cv::Mat(H), cv::Size(c.width, c.height), cv::INTER_AREA, cv::BORDER_CONSTANT,
                      cv::Scalar(thermal ? 20000 : 255 * 120));
  if (!thermal) view.convertTo(view, CV_8U, 1.0 / 255);
  return view;
}

TEST(ThermalVisible, ComposedFromTwoLidarCameraExtrinsics) {
  const Rig rig = defaultRig();
  const Eigen::Isometry3d T_T_C = thermalFromVisible(rig.thermal.T_cam_L, rig.rgb.T_cam_L);
  const Eigen::Vector3d p_L(3.0, -1.0, 0.5);
  EXPECT_LT((T_T_C * (rig.rgb.T_cam_L * p_L) - rig.thermal.T_cam_L * p_L).norm(), 1e-12);
}

TEST(ThermalVisible, StereoOnAHeatedChessboardRecoversTheRelativePose) {
  const fs::path dir = fs::temp_directory_path() / "thermomap_test_thermal_visible";
  fs::remove_all(dir);
  fs::create_directories(dir / "thermal");
  fs::create_directories(dir / "visible");
  // Undistorted cameras (the warp renders a pinhole): the relative pose is what is tested.
  CameraModel visible{1280, 1024, 900, 900, 639.5, 511.5, 0, 0, 0, 0, 0};
  CameraModel thermal{640, 512, 560, 560, 319.5, 255.5, 0, 0, 0, 0, 0};
  Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();
  T_T_C.linear() = (Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  T_T_C.translation() = Eigen::Vector3d(-0.12, 0.01, 0.005);
  const int cols = 7, rows = 5;
  const double square = 0.06;
  const double poses[][6] = {{0.1, -0.2, 0.05, -0.2, -0.12, 1.4}, {-0.3, 0.1, 0.1, -0.25, -0.15, 1.6},
                             {0.25, 0.3, -0.1, -0.1, -0.1, 1.3},  {-0.1, -0.35, 0.2, -0.2, -0.05, 1.5},
                             {0.35, -0.1, 0.0, -0.3, -0.15, 1.7}};
  std::vector<fs::path> tImages, vImages;
  int i = 0;
  for (const auto& p : poses) {
    const Eigen::Vector3d w(p[0], p[1], p[2]);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    const Eigen::Vector3d t(p[3], p[4], p[5]);
    // (Not "v" + std::to_string(i): GCC 12 warns falsely, -Wrestrict.)
    const std::string index = std::to_string(i++) + ".png";
    vImages.push_back(dir / "visible" / ("v" + index));
    tImages.push_back(dir / "thermal" / ("t" + index));
    cv::imwrite(vImages.back().string(), renderBoard(visible, R, t, cols, rows, square, false));
    cv::imwrite(tImages.back().string(),
                renderBoard(thermal, T_T_C.linear() * R, T_T_C.linear() * t + T_T_C.translation(), cols, rows, square, true));
  }
  IntrinsicsOptions target;
  target.cols = cols;
  target.rows = rows;
  target.square = square;
  const StereoResult r = calibrateThermalVisibleStereo(tImages, vImages, thermal, visible, target);
  EXPECT_EQ(r.used.size(), 5u);
  EXPECT_LT(r.rms, 0.5);
  const double deg = Eigen::AngleAxisd(r.T_thermal_visible.linear() * T_T_C.linear().transpose()).angle() * 180 / M_PI;
  EXPECT_LT(deg, 0.1);
  EXPECT_LT((r.T_thermal_visible.translation() - T_T_C.translation()).norm(), 0.003);

  // A size mismatch names the file.
  try {
    calibrateThermalVisibleStereo(vImages, vImages, thermal, visible, target);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("v0.png: the image is 1280x1024"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace thermomap::estimator

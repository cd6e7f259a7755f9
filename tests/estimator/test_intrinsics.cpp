// Zhang intrinsics on OpenCV's real chessboard photos (against OpenCV's published calibration of
// them) and on rendered 16-bit "thermal" views of a heated asymmetric circle grid (against the
// camera that rendered them).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "estimator/calib/intrinsics.hpp"
#include "support/shared_data.hpp"

namespace thermomap::estimator {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> imagesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".jpg" || e.path().extension() == ".png") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Intrinsics, RealChessboardMatchesOpenCvsPublishedCalibration) {
  const fs::path dir = test::sharedData("checkerboard_left");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  cv::FileStorage published((dir / "left_intrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat K;
  double publishedRms = 0;
  published["camera_matrix"] >> K;
  published["avg_reprojection_error"] >> publishedRms;

  IntrinsicsOptions o;
  o.cols = 9;
  o.rows = 6;
  o.square = 0.025;
  o.fixAspect = true;
  const IntrinsicsResult r = calibrateIntrinsics(imagesIn(dir), o);
  EXPECT_EQ(r.used.size(), 13u);
  EXPECT_TRUE(r.notFound.empty());
  EXPECT_NEAR(r.camera.fx, K.at<double>(0, 0), 0.005 * K.at<double>(0, 0));
  EXPECT_NEAR(r.camera.fy, K.at<double>(1, 1), 0.005 * K.at<double>(1, 1));
  EXPECT_DOUBLE_EQ(r.camera.fx, r.camera.fy);  // aspect fixed
  EXPECT_NEAR(r.camera.cx, K.at<double>(0, 2), 2.0);
  EXPECT_NEAR(r.camera.cy, K.at<double>(1, 2), 2.0);
  EXPECT_NEAR(r.rms, publishedRms, 0.05);
  ASSERT_EQ(r.perViewError.size(), 13u);
  // left02 is the published calibration's worst view too (1.18 px).
  EXPECT_EQ(std::max_element(r.perViewError.begin(), r.perViewError.end()) - r.perViewError.begin(), 1);
}

// A 16-bit thermal view of a heated asymmetric circle grid (warm circles on a cooler board),
// rendered by a known pinhole camera.
cv::Mat renderThermalView(const cv::Matx33d& K, const cv::Vec3d& rvec, const cv::Vec3d& tvec, int cols, int rows,
                          double spacing) {
  const double pxPerMetre = 4000;  // of the board image
  const double width = (2 * cols + 1) * spacing, height = (rows + 1) * spacing;
  cv::Mat board(int(height * pxPerMetre), int(width * pxPerMetre), CV_16U, cv::Scalar(20000));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double x = (2 * c + r % 2 + 1) * spacing, y = (r + 1) * spacing;
      cv::circle(board, cv::Point(int(x * pxPerMetre), int(y * pxPerMetre)), int(0.3 * spacing * pxPerMetre),
                 cv::Scalar(36000), -1, cv::LINE_AA);
    }
  // Board pixel (u, v) -> board point (u / s - spacing, v / s - spacing, 0) -> image.
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  const cv::Matx33d boardToPlane(1 / pxPerMetre, 0, -spacing, 0, 1 / pxPerMetre, -spacing, 0, 0, 1);
  const cv::Matx33d planeToImage =
      K * cv::Matx33d(R(0, 0), R(0, 1), tvec[0], R(1, 0), R(1, 1), tvec[1], R(2, 0), R(2, 1), tvec[2]);
  cv::Mat view;
  cv::warpPerspective(board, view, cv::Mat(planeToImage * boardToPlane), cv::Size(640, 512), cv::INTER_AREA,
                      cv::BORDER_CONSTANT, cv::Scalar(15000));
  return view;
}

TEST(Intrinsics, HeatedCircleGridIn16BitThermalImages) {
  const fs::path dir = fs::temp_directory_path() / "thermomap_test_intrinsics_thermal";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const cv::Matx33d K(520, 0, 322, 0, 520, 254, 0, 0, 1);
  const int cols = 4, rows = 11;
  const double spacing = 0.02;
  const cv::Vec3d poses[][2] = {{{0.1, -0.2, 0.05}, {-0.05, -0.1, 0.5}},  {{-0.25, 0.1, 0.1}, {-0.06, -0.1, 0.55}},
                                {{0.3, 0.25, -0.1}, {-0.1, -0.12, 0.6}},  {{-0.1, -0.35, 0.2}, {-0.04, -0.09, 0.5}},
                                {{0.35, -0.1, 0.0}, {-0.08, -0.1, 0.45}}, {{0.05, 0.4, -0.15}, {-0.07, -0.11, 0.58}}};
  int i = 0;
  for (const auto& p : poses)
    cv::imwrite((dir / ("view" + std::to_string(i++) + ".png")).string(), renderThermalView(K, p[0], p[1], cols, rows, spacing));
  cv::imwrite((dir / "zz_no_target.png").string(), cv::Mat(512, 640, CV_16U, cv::Scalar(18000)));

  IntrinsicsOptions o;
  o.pattern = CalibrationPattern::AsymmetricCircles;
  o.cols = cols;
  o.rows = rows;
  o.square = spacing;
  const IntrinsicsResult r = calibrateIntrinsics(imagesIn(dir), o);
  EXPECT_EQ(r.used.size(), 6u);
  ASSERT_EQ(r.notFound.size(), 1u);
  EXPECT_NE(r.notFound[0].find("zz_no_target.png"), std::string::npos);
  EXPECT_NEAR(r.camera.fx, 520.0, 0.01 * 520.0);
  EXPECT_NEAR(r.camera.fy, 520.0, 0.01 * 520.0);
  EXPECT_NEAR(r.camera.cx, 322.0, 3.0);
  EXPECT_NEAR(r.camera.cy, 254.0, 3.0);
  EXPECT_LT(r.rms, 0.3);
}

TEST(Intrinsics, BadInputIsAClearError) {
  IntrinsicsOptions o;
  EXPECT_THROW(calibrateIntrinsics({"/nonexistent/a.png"}, o), InputError);
  const fs::path dir = fs::temp_directory_path() / "thermomap_test_intrinsics_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  cv::imwrite((dir / "a.png").string(), cv::Mat(48, 64, CV_8U, cv::Scalar(100)));
  cv::imwrite((dir / "b.png").string(), cv::Mat(40, 64, CV_8U, cv::Scalar(100)));
  try {
    calibrateIntrinsics({dir / "a.png", dir / "b.png"}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.png: 64x40, the other images are 64x48"), std::string::npos) << e.what();
  }
  try {
    calibrateIntrinsics({dir / "a.png"}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("found in 0 of 1 images"), std::string::npos) << e.what();
  }
  o.square = 0;
  EXPECT_THROW(calibrateIntrinsics({dir / "a.png"}, o), InputError);
  EXPECT_THROW(parseCalibrationPattern("charuco"), InputError);
}

}  // namespace
}  // namespace thermomap::estimator

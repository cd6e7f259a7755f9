// `thermomap calibrate intrinsics` as a user runs it on OpenCV's chessboard photos.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "support/run_cli.hpp"
#include "support/shared_data.hpp"

namespace {

namespace fs = std::filesystem;
using thermomap::test::runThermomap;

TEST(CalibrateCli, IntrinsicsWritesOpenCvAndRosYaml) {
  const fs::path dir = thermomap::test::sharedData("checkerboard_left");
  THERMOMAP_REQUIRE_SHARED_DATA(dir);
  const fs::path out = fs::temp_directory_path() / "thermomap_test_calibrate";
  fs::remove_all(out);
  fs::create_directories(out);
  const auto r = runThermomap("calibrate intrinsics --images " + dir.string() +
                              " --pattern chessboard --cols 9 --rows 6 --square 0.025 --fix-aspect --out " +
                              (out / "left.yaml").string() + " --ros " + (out / "left_ros.yaml").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("RMS reprojection error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("left02.jpg: 1."), std::string::npos) << "per-image errors are printed:\n" << r.output;

  cv::FileStorage ours((out / "left.yaml").string(), cv::FileStorage::READ), published(
      (dir / "left_intrinsics.yml").string(), cv::FileStorage::READ);
  cv::Mat K, Kp, D;
  ours["camera_matrix"] >> K;
  ours["distortion_coefficients"] >> D;
  published["camera_matrix"] >> Kp;
  EXPECT_EQ(int(ours["image_width"]), 640);
  EXPECT_EQ(int(ours["image_height"]), 480);
  EXPECT_NEAR(K.at<double>(0, 0), Kp.at<double>(0, 0), 0.005 * Kp.at<double>(0, 0));
  EXPECT_EQ(D.total(), 5u);
  EXPECT_NEAR(double(ours["avg_reprojection_error"]), double(published["avg_reprojection_error"]), 0.05);
  cv::Mat perView;
  ours["per_view_reprojection_errors"] >> perView;
  EXPECT_EQ(perView.total(), 13u);

  std::ifstream ros(out / "left_ros.yaml");
  std::stringstream text;
  text << ros.rdbuf();
  for (const char* key : {"image_width: 640", "camera_matrix:", "distortion_model: plumb_bob", "rectification_matrix:",
                          "projection_matrix:"})
    EXPECT_NE(text.str().find(key), std::string::npos) << key;
}

TEST(CalibrateCli, BadInputIsOneClearLine) {
  const auto missing = runThermomap("calibrate intrinsics --images /nonexistent --cols 9 --rows 6 --square 0.025 --out /tmp/x.yaml");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("/nonexistent: not a folder of images"), std::string::npos) << missing.output;
  EXPECT_EQ(runThermomap("calibrate intrinsics --images /tmp --cols 9 --rows 6 --square 0.025 --model fisheye --out /tmp/x.yaml").code, 2);
  EXPECT_EQ(runThermomap("calibrate intrinsics --cols 9").code, 2);
  EXPECT_EQ(runThermomap("calibrate").code, 2);
}

}  // namespace

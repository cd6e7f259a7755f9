// `thermomap calibrate lidar-camera` and `thermomap calibrate thermal-visible` as a user runs them:
// bad input is one clear error naming the file (exit 1), a scene without edges is refused as not
// observable, and the thermal-visible extrinsic lands in the rig YAML.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/rig.hpp"
#include "drivers/rig_yaml.hpp"
#include "support/run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using thermomap::test::runThermomap;

struct Files {
  fs::path dir, camera, init, cloud, image;
};

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A 640x480 camera, an identity-ish extrinsic, a single flat wall 5 m ahead (no edges in 3D),
// and a photo full of edges.
Files makeFiles(const std::string& name) {
  Files f;
  f.dir = fs::temp_directory_path() / ("thermomap_test_calib_" + name);
  fs::remove_all(f.dir);
  fs::create_directories(f.dir);
  f.camera = f.dir / "cam.yaml";
  writeText(f.camera,
            "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [500, 0, 319.5, 0, 500, 239.5, 0, "
            "0, 1]}\ndistortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n");
  f.init = f.dir / "init.yaml";
  // LiDAR x forward, y left, z up -> camera z forward, x right, y down.
  writeText(f.init, "T_camera_lidar: [0, -1, 0, 0,  0, 0, -1, 0,  1, 0, 0, 0,  0, 0, 0, 1]\n");
  f.cloud = f.dir / "wall.ply";
  std::ofstream ply(f.cloud);
  const int n = 120;
  ply << "ply\nformat ascii 1.0\nelement vertex " << n * n << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) ply << 5.0 << " " << -3.0 + 6.0 * i / n << " " << -2.0 + 4.0 * j / n << "\n";
  ply.close();
  f.image = f.dir / "photo.png";
  cv::Mat photo(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  for (int k = 0; k < 8; ++k) cv::rectangle(photo, cv::Rect(40 + 70 * k, 60 + 20 * k, 50, 200), cv::Scalar(220, 220, 220), -1);
  cv::imwrite(f.image.string(), photo);
  return f;
}

std::string lidarCamera(const Files& f, const fs::path& cloud, const fs::path& image, const fs::path& camera) {
  return "calibrate lidar-camera --cloud " + cloud.string() + " --image " + image.string() + " --camera " +
         camera.string() + " --init " + f.init.string() + " --out " + (f.dir / "E.yaml").string();
}

TEST(CalibrateExtrinsicsCli, BadInputNamesTheFile) {
  const Files f = makeFiles("bad");
  const auto missing = runThermomap(lidarCamera(f, f.dir / "nope.pcd", f.image, f.camera));
  EXPECT_EQ(missing.code, 1) << missing.output;
  EXPECT_NE(missing.output.find("nope.pcd"), std::string::npos) << missing.output;

  const auto noImage = runThermomap(lidarCamera(f, f.cloud, f.dir / "nope.png", f.camera));
  EXPECT_EQ(noImage.code, 1) << noImage.output;
  EXPECT_NE(noImage.output.find("nope.png"), std::string::npos) << noImage.output;

  const fs::path small = f.dir / "small.png";
  cv::imwrite(small.string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 0, 0)));
  const auto size = runThermomap(lidarCamera(f, f.cloud, small, f.camera));
  EXPECT_EQ(size.code, 1) << size.output;
  EXPECT_NE(size.output.find("small.png: the image is 320x240 but the camera file"), std::string::npos) << size.output;

  const fs::path empty = f.dir / "empty.ply";
  writeText(empty, "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  const auto none = runThermomap(lidarCamera(f, empty, f.image, f.camera));
  EXPECT_EQ(none.code, 1) << none.output;
  EXPECT_NE(none.output.find("empty.ply"), std::string::npos) << none.output;

  const auto noCamera = runThermomap(lidarCamera(f, f.cloud, f.image, f.dir / "nocam.yaml"));
  EXPECT_EQ(noCamera.code, 1) << noCamera.output;
  EXPECT_NE(noCamera.output.find("nocam.yaml"), std::string::npos) << noCamera.output;

  EXPECT_EQ(runThermomap("calibrate lidar-camera --cloud " + f.cloud.string() + " --cloud " + f.cloud.string() +
                         " --image " + f.image.string() + " --camera " + f.camera.string() + " --init " +
                         f.init.string() + " --out " + (f.dir / "E.yaml").string())
                .code,
            2);  // unpaired --cloud/--image
  EXPECT_FALSE(fs::exists(f.dir / "E.yaml"));
}

TEST(CalibrateExtrinsicsCli, ASingleWallIsNotObservable) {
  const Files f = makeFiles("wall");
  const auto r = runThermomap(lidarCamera(f, f.cloud, f.image, f.camera));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("not observable"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("weak directions"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(f.dir / "E.yaml")) << "no confident answer is written";
  EXPECT_TRUE(fs::exists(f.dir / "E_overlay.png")) << "the overlay shows a person why";
}

TEST(CalibrateExtrinsicsCli, ThermalVisibleFromTwoExtrinsicsIntoTheRig) {
  const fs::path dir = fs::temp_directory_path() / "thermomap_test_calib_tv";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const thermomap::Rig truth = thermomap::defaultRig();
  auto writeT = [&](const fs::path& p, const Eigen::Isometry3d& T) {
    std::ofstream out(p);
    out.precision(17);
    out << "T_camera_lidar: [";
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out << (r + c ? ", " : "") << T.matrix()(r, c);
    out << "]\n";
  };
  writeT(dir / "rgb.yaml", truth.rgb.T_cam_L);
  writeT(dir / "thermal.yaml", truth.thermal.T_cam_L);
  thermomap::Rig start = truth;
  start.rgb.T_cam_L = Eigen::Isometry3d::Identity();
  start.thermal.T_cam_L = Eigen::Isometry3d::Identity();
  thermomap::drivers::writeRigYaml((dir / "rig.yaml").string(), start);
  const auto r = runThermomap("calibrate thermal-visible --visible-extrinsic " + (dir / "rgb.yaml").string() +
                              " --thermal-extrinsic " + (dir / "thermal.yaml").string() + " --rig " +
                              (dir / "rig.yaml").string() + " --rig-out " + (dir / "rig_out.yaml").string() +
                              " --out " + (dir / "tv.yaml").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const thermomap::Rig out = thermomap::drivers::readRigYaml((dir / "rig_out.yaml").string());
  EXPECT_TRUE(out.rgb.T_cam_L.isApprox(truth.rgb.T_cam_L, 1e-9));
  EXPECT_TRUE(out.thermal.T_cam_L.isApprox(truth.thermal.T_cam_L, 1e-9));
  EXPECT_EQ(out.thermal.model.width, truth.thermal.model.width);  // the rest is kept
  // The written T_thermal_visible maps a visible-camera point where the thermal camera sees it.
  std::ifstream tv(dir / "tv.yaml");
  std::stringstream text;
  text << tv.rdbuf();
  EXPECT_NE(text.str().find("T_thermal_visible:"), std::string::npos) << text.str();
  const Eigen::Isometry3d expected = truth.thermal.T_cam_L * truth.rgb.T_cam_L.inverse();
  std::ostringstream first;
  first.precision(12);
  first << "data: [" << expected.matrix()(0, 0) << ",";
  EXPECT_NE(text.str().find(first.str()), std::string::npos) << text.str();

  EXPECT_EQ(runThermomap("calibrate thermal-visible --out " + (dir / "x.yaml").string()).code, 2);
  const auto missing = runThermomap("calibrate thermal-visible --visible-extrinsic " + (dir / "nope.yaml").string() +
                                    " --thermal-extrinsic " + (dir / "thermal.yaml").string() + " --out " +
                                    (dir / "x.yaml").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.output.find("nope.yaml"), std::string::npos) << missing.output;
}

}  // namespace

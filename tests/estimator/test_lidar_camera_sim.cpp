// LiDAR-camera edge calibration against the simulator, where the true rig is known: LiDAR edges
// (accumulated Avia scans around eight camera frames of a plaza loop) projected with the true extrinsic
// land on the image edges of the visible and the thermal camera, and not with a wrong one; scenes
// with too few edges (one plane, one wall-floor corner) are reported not observable with the weak
// directions; from 3 deg / 10 cm off, eight views of one walk loop bring the visible extrinsic
// back within 0.1 deg / 1 cm on both scenes, the thermal one within 0.2 deg / 2 cm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "estimator/test_lidar_camera_views.hpp"

namespace thermomap::estimator {
namespace {

using drivers::sim::Sensor;

// Fraction of the projected LiDAR edge points within 2 px of an image edge pixel.
double fractionOnEdges(const LidarCameraView& v, const CameraModel& c, const Eigen::Isometry3d& T,
                          const LidarCameraOptions& o, int& count) {
  const Image mask = extractImageEdges(v.image, o.thermal, o.image);
  cv::Mat m(mask.height, mask.width, CV_8UC1, const_cast<std::uint8_t*>(mask.data.data()), mask.stride), dist;
  cv::distanceTransform(255 - m, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  std::vector<float> d;
  for (const EdgePoint& e : extractLidarEdges(v.cloud, o.lidar)) {
    const Eigen::Vector3d p = T * e.point;
    if (p.z() < 0.5) continue;
    const Eigen::Vector2d uv = c.project(p);
    const int x = int(std::lround(uv.x())), y = int(std::lround(uv.y()));
    if (x < 0 || y < 0 || x >= c.width || y >= c.height) continue;
    d.push_back(dist.at<float>(y, x));
  }
  count = int(d.size());
  if (d.empty()) return 0;
  return double(std::count_if(d.begin(), d.end(), [](float x) { return x <= 2.0f; })) / double(d.size());
}

// One loop of the walk (about 40 s) and eight views spread over it: from different places near
// and far edges differ in parallax, which is what pins the translation (one static view leaves it
// drifting by centimetres even started at the truth).
const drivers::sim::Simulator& walkLoop(const std::string& scene) {
  static std::map<std::string, std::unique_ptr<drivers::sim::Simulator>> sims;
  auto& sim = sims[scene];
  if (!sim) {
    drivers::sim::SimOptions o;
    o.scene = scene;
    o.duration = 40;
    sim = std::make_unique<drivers::sim::Simulator>(o);
  }
  return *sim;
}

std::vector<LidarCameraView> loopViews(const std::string& scene, Sensor camera) {
  std::vector<LidarCameraView> views;
  for (int frame : {10, 70, 120, 170, 220, 270, 320, 370})
    views.push_back(test::simulatedView(walkLoop(scene), camera, frame, 0.5));
  return views;
}

class SimulatedRig : public ::testing::TestWithParam<Sensor> {};

// Pooled over the loop's eight views: in one view the edges no camera can see may dominate (the
// crease between a shaded wall and the shaded canopy above it has no contrast in either image, as
// on a real site).
TEST_P(SimulatedRig, LidarEdgesLandOnImageEdgesWithTheTrueExtrinsicOnly) {
  const Sensor camera = GetParam();
  const drivers::sim::Simulator& sim = walkLoop("plaza");
  const RigCamera& cam = camera == Sensor::Rgb ? sim.rig().rgb : sim.rig().thermal;
  const Eigen::Isometry3d wrong = test::perturbed(cam.T_cam_L, 3.0, 0.1, 1);
  LidarCameraOptions o;
  o.thermal = camera == Sensor::Thermal;
  double onTruth = 0, onWrong = 0;
  int n = 0, nWrong = 0;
  for (const LidarCameraView& v : loopViews("plaza", camera)) {
    int k = 0;
    const double truth = fractionOnEdges(v, cam.model, cam.T_cam_L, o, k);
    onTruth += truth * k;
    n += k;
    const double off = fractionOnEdges(v, cam.model, wrong, o, k);
    onWrong += off * k;
    nWrong += k;
  }
  const double atTruth = onTruth / std::max(n, 1), atWrong = onWrong / std::max(nWrong, 1);
  std::cout << "on edges within 2 px: " << atTruth << " of " << n << " at the truth, " << atWrong << " of " << nWrong
            << " 3 deg / 10 cm off\n";
  EXPECT_GT(n, 8 * 300);
  // Measured: visible 0.60 vs 0.11, thermal 0.50 vs 0.21 (Canny on a 0.7 px blur, 1.5 px thermal).
  EXPECT_GT(atTruth, camera == Sensor::Rgb ? 0.55 : 0.4);
  EXPECT_GT(atTruth, (camera == Sensor::Rgb ? 5 : 2) * atWrong);
}

// The targets for the visible camera: 0.1 deg and 1 cm from 3 deg / 10 cm off. Measured
// (bench_calibration, seeds 1-3): plaza 0.025-0.038 deg, 0.45-0.73 cm; hall 0.038 deg, 0.23 cm.
TEST(TargetlessCalibration, VisibleConvergesFromThreeDegreesAndTenCentimetres) {
  for (const auto& [scene, seeds] : {std::pair<std::string, std::vector<unsigned>>{"plaza", {1, 2}}, {"hall", {1}}}) {
    const RigCamera& cam = walkLoop(scene).rig().rgb;
    const std::vector<LidarCameraView> views = loopViews(scene, Sensor::Rgb);
    for (unsigned seed : seeds) {
      const LidarCameraResult r = calibrateLidarCamera(views, cam.model, test::perturbed(cam.T_cam_L, 3.0, 0.10, seed), {});
      const double rot = test::rotationErrorDeg(r.T_camera_lidar, cam.T_cam_L);
      const double trans = test::translationError(r.T_camera_lidar, cam.T_cam_L);
      std::cout << scene << " seed " << seed << ": " << rot << " deg, " << trans * 100 << " cm, " << r.matches
                << " matches, " << r.meanResidualPx << " px\n";
      EXPECT_TRUE(r.observable) << scene << " seed " << seed;
      EXPECT_LE(rot, 0.1) << scene << " seed " << seed;
      EXPECT_LE(trans, 0.01) << scene << " seed " << seed;
      EXPECT_LT(r.meanResidualPx, 0.5) << scene << " seed " << seed;
    }
  }
}

// The targets for the thermal camera: 0.2 deg and 2 cm from 3 deg / 10 cm off. Measured
// (bench_calibration, seeds 1-3 alike): plaza 0.015 deg, 0.22 cm; hall 0.018 deg, 0.42 cm. It
// takes the sub-pixel peak on the raw temperatures with little blur (the edge test below): with
// the Canny image's 1.5 px, plaza 0.19 deg / 3.0 cm, the same started at the truth.
TEST(TargetlessCalibration, ThermalConvergesFromThreeDegreesAndTenCentimetres) {
  for (const std::string scene : {"plaza", "hall"}) {
    const RigCamera& cam = walkLoop(scene).rig().thermal;
    LidarCameraOptions o;
    o.thermal = true;
    const LidarCameraResult r = calibrateLidarCamera(loopViews(scene, Sensor::Thermal), cam.model,
                                                     test::perturbed(cam.T_cam_L, 3.0, 0.10, 1), o);
    const double rot = test::rotationErrorDeg(r.T_camera_lidar, cam.T_cam_L);
    const double trans = test::translationError(r.T_camera_lidar, cam.T_cam_L);
    std::cout << scene << " thermal: " << rot << " deg, " << trans * 100 << " cm, " << r.matches << " matches\n";
    EXPECT_TRUE(r.observable) << scene;
    EXPECT_LE(rot, 0.2) << scene;
    EXPECT_LE(trans, 0.02) << scene;
    EXPECT_LT(r.meanResidualPx, 0.5) << scene;
  }
}

// A thermal edge as the simulator draws a wall top against the sky: a 4 K step (counts of 0.01 K)
// at x0 with the wall cooling by 0.6 K per pixel away from it over 4 px, area-sampled, lens blur
// 0.7 px. The slope beside the step pulls the gradient peak towards the sky by about
// slope / step * sigma^2: the sub-pixel points lie within 0.25 px of x0 with the default little
// blur on the raw temperatures (measured 0.17-0.19 px), about half a pixel off with the Canny
// image's 1.5 px (measured 0.46-0.51 px).
TEST(ImageEdges, ThermalSubPixelEdgeBesideATemperatureSlope) {
  for (const double x0 : {100.0, 100.3, 100.5, 100.8}) {
    const int W = 200, H = 120;
    cv::Mat f(H, W, CV_32F);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        double acc = 0;
        for (int k = 0; k < 16; ++k) {
          const double u = x - 0.5 + (k + 0.5) / 16;
          acc += u < x0 ? 20000 : 20400 - 60 * std::min(u - x0, 4.0);
        }
        f.at<float>(y, x) = float(acc / 16);
      }
    cv::GaussianBlur(f, f, cv::Size(0, 0), 0.7);
    Image image(W, H, PixelFormat::Gray16);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) image.row<std::uint16_t>(y)[x] = std::uint16_t(std::lround(f.at<float>(y, x)));
    auto meanOffset = [&](const ImageEdgeOptions& o) {
      double sum = 0;
      int n = 0;
      for (const Eigen::Vector2d& p : extractImageEdgePoints(image, true, o)) {
        if (p.y() < 10 || p.y() > H - 10) continue;  // the image border
        EXPECT_LT(std::abs(p.x() - x0), 3.0) << "an edge point away from the step";
        sum += p.x() - x0;
        ++n;
      }
      EXPECT_GT(n, 90);
      return n ? sum / n : 1e9;
    };
    const double now = meanOffset({});
    ImageEdgeOptions wide;
    wide.thermalPeakBlurSigma = 1.5;
    const double withWideBlur = meanOffset(wide);
    std::cout << "x0 " << x0 << ": mean offset " << now << " px, with a 1.5 px blur " << withWideBlur << " px\n";
    EXPECT_LT(std::abs(now), 0.25) << x0;
    EXPECT_LT(withWideBlur, -0.4) << x0 << ": the slope's pull on a wide blur";
  }
}

INSTANTIATE_TEST_SUITE_P(Plaza, SimulatedRig, ::testing::Values(Sensor::Rgb, Sensor::Thermal),
                         [](const auto& p) { return p.param == Sensor::Rgb ? "Visible" : "Thermal"; });

// Points on planes through a camera looking along LiDAR x, and a photo with edges everywhere.
LidarCameraView syntheticView(bool withFloor) {
  LidarCameraView v;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 150; ++j) {
      v.cloud.emplace_back(6.5f, -4.0f + 8.0f * float(i) / 200, -1.5f + 4.0f * float(j) / 150);  // a wall
      if (withFloor) v.cloud.emplace_back(1.5f + 5.0f * float(j) / 150, -4.0f + 8.0f * float(i) / 200, -1.5f);
    }
  v.image = Image(640, 480, PixelFormat::Gray8);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) v.image.row<std::uint8_t>(y)[x] = std::uint8_t(((x / 40 + y / 40) % 2) ? 200 : 60);
  return v;
}

CameraModel syntheticCamera() { return {640, 480, 500, 500, 319.5, 239.5, 0, 0, 0, 0, 0}; }

Eigen::Isometry3d lidarToCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // LiDAR x forward, z up -> camera z forward, y down
  return T;
}

TEST(LidarCameraObservability, ASinglePlaneHasNoEdgesAndIsNotObservable) {
  const LidarCameraResult r = calibrateLidarCamera({syntheticView(false)}, syntheticCamera(), lidarToCamera(), {});
  EXPECT_EQ(r.lidarEdgePoints, 0);
  EXPECT_FALSE(r.observable);
  EXPECT_FALSE(r.weakDirections.empty());
}

TEST(LidarCameraObservability, OneWallFloorEdgeLeavesWeakDirections) {
  LidarCameraOptions o;
  const LidarCameraResult r = calibrateLidarCamera({syntheticView(true)}, syntheticCamera(), lidarToCamera(), o);
  EXPECT_GT(r.lidarEdgePoints, 100) << "the wall-floor corner is found";
  EXPECT_FALSE(r.observable);
  // One straight edge cannot fix every direction of the pose: the verdict names what is weak.
  ASSERT_FALSE(r.weakDirections.empty());
  EXPECT_NE(r.weakDirections.front().find("translation along"), std::string::npos)
      << ::testing::PrintToString(r.weakDirections);
}

TEST(LidarCameraInput, EmptyCloudAndWrongImageSizeAreInputErrors) {
  LidarCameraView v = syntheticView(false);
  v.cloud.clear();
  EXPECT_THROW(calibrateLidarCamera({v}, syntheticCamera(), lidarToCamera(), {}), InputError);
  LidarCameraView w = syntheticView(false);
  w.image = Image(320, 240, PixelFormat::Gray8);
  try {
    calibrateLidarCamera({w}, syntheticCamera(), lidarToCamera(), {});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  }
  EXPECT_THROW(calibrateLidarCamera({}, syntheticCamera(), lidarToCamera(), {}), InputError);
}

}  // namespace
}  // namespace thermomap::estimator

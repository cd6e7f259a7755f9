// LiDAR-camera edge calibration against the simulator, where the true rig is known: LiDAR edges
// (accumulated Avia scans around a camera frame of the plaza) projected with the true extrinsic
// land on the image edges of the visible and the thermal camera, and not with a wrong one; scenes
// with too few edges (one plane, one wall-floor corner) are reported not observable with the weak
// directions.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "estimator/test_lidar_camera_views.hpp"

namespace thermomap::estimator {
namespace {

using drivers::sim::Sensor;

const drivers::sim::Simulator& plaza() {
  static const drivers::sim::Simulator sim([] {
    drivers::sim::SimOptions o;
    o.scene = "plaza";
    o.duration = 3;
    return o;
  }());
  return sim;
}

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

class SimulatedRig : public ::testing::TestWithParam<Sensor> {};

TEST_P(SimulatedRig, LidarEdgesLandOnImageEdgesWithTheTrueExtrinsicOnly) {
  const Sensor camera = GetParam();
  const auto& sim = plaza();
  const RigCamera& cam = camera == Sensor::Rgb ? sim.rig().rgb : sim.rig().thermal;
  const LidarCameraView v = test::simulatedView(sim, camera, 10, 0.5);
  LidarCameraOptions o;
  o.thermal = camera == Sensor::Thermal;
  int n = 0, nWrong = 0;
  const double atTruth = fractionOnEdges(v, cam.model, cam.T_cam_L, o, n);
  const double atWrong = fractionOnEdges(v, cam.model, test::perturbed(cam.T_cam_L, 3.0, 0.1, 1), o, nWrong);
  std::cout << "on edges within 2 px: " << atTruth << " of " << n << " at the truth, " << atWrong << " of " << nWrong
            << " 3 deg / 10 cm off\n";
  EXPECT_GT(n, 300);
  // Measured: visible 0.72 vs 0.09, thermal 0.76 vs 0.30 (with depth-discontinuity edges and
  // gradient-percentile Canny thresholds; before them 0.56 vs 0.06 and 0.32 vs 0.18).
  EXPECT_GT(atTruth, 0.6);
  EXPECT_GT(atTruth, (camera == Sensor::Rgb ? 5 : 2) * atWrong);
}

// What the targetless method reaches today (the targets, 0.1 deg / 1 cm from 3 deg / 10
// cm, are not met: see the README): started at the truth it stays close, i.e. the truth is a
// minimum of the edge cost; started 3 deg / 10 cm off it gets the rotation within about 1 deg but
// the translation only within tens of centimetres (bench_calibration).
TEST(TargetlessCalibration, TheTrueExtrinsicIsAMinimumOfTheEdgeCost) {
  const auto& sim = plaza();
  const RigCamera& cam = sim.rig().rgb;
  const LidarCameraView v = test::simulatedView(sim, Sensor::Rgb, 10, 0.5);
  const LidarCameraResult r = calibrateLidarCamera({v}, cam.model, cam.T_cam_L, {});
  const double rot = test::rotationErrorDeg(r.T_camera_lidar, cam.T_cam_L);
  const double trans = test::translationError(r.T_camera_lidar, cam.T_cam_L);
  std::cout << "from the truth: " << rot << " deg, " << trans * 100 << " cm, " << r.matches << " matches, "
            << r.meanResidualPx << " px\n";
  // Measured with this one static frame: 0.31 deg, 5.5 cm, 1343 matches, 0.30 px (with the two
  // frames of bench_calibration: 0.11 deg, 1.7 cm): even at the truth the fit drifts, mostly in
  // translation, which the far edges barely constrain.
  EXPECT_TRUE(r.observable);
  EXPECT_LT(rot, 0.4);
  EXPECT_LT(trans, 0.07);
  EXPECT_LT(r.meanResidualPx, 0.5);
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

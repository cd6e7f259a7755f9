// The real LiDAR scan and photo in ../shared/data/lidar_camera_pair (a street: one spinning scan,
// 101,340 points). The issue asks that the targetless calibration converge back from the
// published extrinsic perturbed by 2 deg / 5 cm; it does not: inside the photo the scan gives no
// plane-intersection edge, 54 depth-discontinuity samples (a tree trunk, the car's and truck's
// outlines) and reflectivity edges mostly in the hedge and grass (the near lane dashes are no
// brighter than the asphalt in this scan), about 20-30 edge matches; even LM alone started at the
// published extrinsic drifts by decimetres. What the
// test holds it to is the robustness rule: such a scene is reported not observable, with
// its weak directions, never returned as a confident answer.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "estimator/calib/lidar_camera.hpp"
#include "estimator/test_lidar_camera_views.hpp"
#include "host/cloud_io.hpp"
#include "host/image_io.hpp"
#include "support/lidar_camera_pair.hpp"
#include "support/shared_data.hpp"

namespace thermomap::estimator {
namespace {

const std::filesystem::path kPair = thermomap::test::sharedData("lidar_camera_pair");

struct RealPair {
  CameraModel camera;
  Eigen::Isometry3d T_camera_lidar = Eigen::Isometry3d::Identity();  // published
  LidarCameraView view;
};

RealPair loadPair() {
  std::map<std::string, std::vector<double>> v = thermomap::test::readPairCalib(kPair / "calib.txt");
  RealPair p;
  p.camera = {1920, 1200, v["K"][0], v["K"][4], v["K"][2], v["K"][5], v["D"][0], v["D"][1], v["D"][2], v["D"][3], 0};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) p.T_camera_lidar.matrix()(r, c) = v["T"][std::size_t(4 * r + c)];
  for (const auto& q : host::readCloud(kPair / "calib.pcd")) {
    p.view.cloud.emplace_back(q.x, q.y, q.z);
    p.view.intensity.push_back(q.w);
  }
  p.view.image = host::readVisibleImage(kPair / "calib.jpg");
  return p;
}

TEST(RealLidarCameraPair, TooFewEdgesInThePhotoAreReportedNotObservable) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPair);
  const RealPair p = loadPair();
  ASSERT_EQ(p.view.cloud.size(), 101340u);
  for (unsigned seed : {0u, 1u, 2u}) {
    const Eigen::Isometry3d init = seed == 0 ? p.T_camera_lidar : test::perturbed(p.T_camera_lidar, 2.0, 0.05, seed);
    const LidarCameraResult r = calibrateLidarCamera({p.view}, p.camera, init, {});
    std::cout << "seed " << seed << ": " << test::rotationErrorDeg(r.T_camera_lidar, p.T_camera_lidar) << " deg, "
              << 100 * test::translationError(r.T_camera_lidar, p.T_camera_lidar) << " cm, " << r.matches
              << " matches\n";
    // Measured: 22-28 matches, 3.8-7.4 deg and 8-37 cm from the published extrinsic.
    EXPECT_GT(r.lidarEdgePoints, 1000) << "the scan's edges are extracted";
    EXPECT_FALSE(r.observable) << "seed " << seed;
    EXPECT_FALSE(r.weakDirections.empty()) << "seed " << seed;
  }
}

}  // namespace
}  // namespace thermomap::estimator

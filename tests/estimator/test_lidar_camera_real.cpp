// The real LiDAR scan and photo in ../shared/data/lidar_camera_pair (a street: one spinning
// 64-beam scan, 101,340 points). The issue asks that the targetless calibration converge back
// from the published extrinsic perturbed by 2 deg / 5 cm; it does not. Inside the photo the scan
// gives no plane-intersection edge; the per-ring depth discontinuities give 155 outline samples
// (the right-hand tree trunks, the truck's top and left side, the car's outline; the range image
// alone gave 52), and reflectivity edges lie mostly in the hedge and grass (the near lane dashes
// are no brighter than the asphalt in this scan): 25-35 edge matches. Even LM alone, started
// exactly at the published extrinsic, settles 0.44 deg / 4.2 cm from it (0.32-0.36 deg and
// 6-10 cm with denser image edges): the edge cost's own minimum lies outside 0.3 deg / 3 cm, so
// no search can reach the target. What the tests hold it to is the robustness rule: such
// a scene is reported not observable, with its weak directions, never as a confident answer.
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

// Depth-discontinuity edge samples that the published extrinsic projects into the photo.
int depthEdgesInPhoto(const RealPair& p) {
  LidarEdgeOptions o;
  o.intensityEdges = false;
  const double r2max = p.camera.maxNormalizedRadius2();
  int n = 0;
  for (const EdgePoint& e : extractLidarEdges(p.view.cloud, o)) {
    const Eigen::Vector3d pc = p.T_camera_lidar * e.point;
    if (pc.z() < 0.3 || (pc.x() * pc.x() + pc.y() * pc.y()) / (pc.z() * pc.z()) > r2max) continue;
    const Eigen::Vector2d uv = p.camera.project(pc);
    n += uv.x() >= 0 && uv.y() >= 0 && uv.x() <= p.camera.width - 1 && uv.y() <= p.camera.height - 1;
  }
  return n;
}

TEST(RealLidarCameraPair, PerRingOutlinesOfTheSingleScanReachThePhoto) {
  THERMOMAP_REQUIRE_SHARED_DATA(kPair);
  const RealPair p = loadPair();
  const int n = depthEdgesInPhoto(p);
  std::cout << n << " depth-edge samples in the photo\n";
  // Measured: 155 (the range image alone, without the per-ring pass: 52).
  EXPECT_GT(n, 130);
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
    for (const std::string& w : r.weakDirections) std::cout << "  weak: " << w << "\n";
    // Measured: 25-34 matches, 3.3-13.7 deg and 6-18 cm from the published extrinsic.
    EXPECT_GT(r.lidarEdgePoints, 1000) << "the scan's edges are extracted";
    EXPECT_FALSE(r.observable) << "seed " << seed;
    EXPECT_FALSE(r.weakDirections.empty()) << "seed " << seed;
  }
}

TEST(RealLidarCameraPair, ASecondSolutionWithAsManyMatchesIsReportedAmbiguous) {
  // Denser image edges (Canny on the strongest 12 %, chains from 30 px): enough edge matches for
  // the count rule and an information matrix that claims well below 0.2 deg / 2 cm, yet the
  // answers lie 3-19 deg from the published extrinsic. The other start's solution, 0.3-17 deg
  // away and nearly as good by its match count, gives it away.
  THERMOMAP_REQUIRE_SHARED_DATA(kPair);
  const RealPair p = loadPair();
  LidarCameraOptions o;
  o.image.strongFraction = 0.12;
  o.image.minContourPx = 30;
  int enoughMatches = 0;  // results only the ambiguity rule refuses
  for (unsigned seed : {0u, 2u, 3u}) {
    const Eigen::Isometry3d init = seed == 0 ? p.T_camera_lidar : test::perturbed(p.T_camera_lidar, 2.0, 0.05, seed);
    const LidarCameraResult r = calibrateLidarCamera({p.view}, p.camera, init, o);
    std::cout << "seed " << seed << ": " << test::rotationErrorDeg(r.T_camera_lidar, p.T_camera_lidar) << " deg, "
              << r.matches << " matches\n";
    for (const std::string& w : r.weakDirections) std::cout << "  weak: " << w << "\n";
    // Measured: 66, 66 and 64 matches, 18.5, 2.9 and 18.5 deg off; the other start 59-65 matches.
    enoughMatches += r.matches >= o.minMatches && r.weakDirections.size() == 1;  // nothing but the ambiguity
    EXPECT_FALSE(r.observable) << "seed " << seed;
    ASSERT_FALSE(r.weakDirections.empty());
    EXPECT_NE(r.weakDirections.back().find("ambiguous"), std::string::npos) << r.weakDirections.back();
  }
  EXPECT_GE(enoughMatches, 2) << "the count and information rules alone would have passed them";
}

}  // namespace
}  // namespace thermomap::estimator

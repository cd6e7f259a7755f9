// Camera evidence: the frame that saw an anomaly candidate best is kept (a closer, more frontal
// one replaces it, a worse one does not), memory stays within its candidates, and the anomaly's
// crop reads the spot temperature the camera saw.
#include <gtest/gtest.h>

#include <cmath>

#include "host/camera_evidence.hpp"

namespace thermomap::host {
namespace {

// Cameras and LiDAR at the IMU, looking along +z: a 160 x 128 thermal camera and a 320 x 256 RGB one.
Rig testRig() {
  Rig r;
  r.thermal.model = {160, 128, 120, 120, 79.5, 63.5};
  r.rgb.model = {320, 256, 240, 240, 159.5, 127.5};
  r.thermal.encoding = PixelFormat::Float32;
  r.rgb.encoding = PixelFormat::Rgb8;
  return r;
}

constexpr double kWallZ = 6.0;  // the wall: the plane z = 6, 20 C, with hot discs on it

struct Disc {
  Eigen::Vector2d centre;
  double radius, celsius;
};

Eigen::Isometry3d poseAt(const Eigen::Vector3d& t, double yawDeg = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yawDeg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// The wall where a pixel's ray meets it, from a camera at T_W_C.
Eigen::Vector3d wallHit(const CameraModel& m, const Eigen::Isometry3d& T_W_C, double u, double v) {
  const Eigen::Vector3d d = T_W_C.linear() * Eigen::Vector3d((u - m.cx) / m.fx, (v - m.cy) / m.fy, 1.0);
  const double t = (kWallZ - T_W_C.translation().z()) / d.z();
  return T_W_C.translation() + t * d;
}

double wallCelsius(const Eigen::Vector3d& p, const std::vector<Disc>& discs) {
  for (const Disc& d : discs)
    if ((p.head<2>() - d.centre).norm() <= d.radius) return d.celsius;
  return 20.0;
}

Image thermalFrame(const Rig& rig, const Eigen::Isometry3d& T_W_I, const std::vector<Disc>& discs) {
  const CameraModel& m = rig.thermal.model;
  Image img(m.width, m.height, PixelFormat::Float32);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) img.row<float>(y)[x] = float(wallCelsius(wallHit(m, T_W_I, x, y), discs));
  return img;
}

Image rgbFrame(const Rig& rig) {
  Image img(rig.rgb.model.width, rig.rgb.model.height, PixelFormat::Rgb8);
  std::fill(img.data.begin(), img.data.end(), std::uint8_t(120));
  return img;
}

// The scan: the wall every 5 cm over 8 m x 8 m.
std::vector<glm::vec4> wallScan() {
  std::vector<glm::vec4> p;
  for (double x = -4; x <= 4; x += 0.05)
    for (double y = -4; y <= 4; y += 0.05) p.push_back(glm::vec4(float(x), float(y), float(kWallZ), 1.0f));
  return p;
}

EvidenceConfig everyFrame() {
  EvidenceConfig c;
  c.every = 1;
  return c;
}

TEST(CameraEvidence, TheBestViewIsKeptAndABetterOneReplacesIt) {
  const Rig rig = testRig();
  const std::vector<Disc> discs{{{1.0, 0.5}, 0.4, 45.0}};
  const std::vector<glm::vec4> scan = wallScan();
  const Image rgb = rgbFrame(rig);
  EvidenceKeeper keeper(rig, everyFrame());
  // Oblique and far first, then frontal and closer, then far again.
  const Eigen::Isometry3d oblique = poseAt({-1.5, 0, 0}, 20), close = poseAt({1.0, 0.5, 2.5}), far = poseAt({0, 0, -3});
  keeper.observe(1000, thermalFrame(rig, oblique, discs), &rgb, oblique, scan);
  ASSERT_EQ(keeper.candidates().size(), 1u);
  const EvidenceCandidate& c = keeper.candidates()[0];
  EXPECT_TRUE(c.hot);
  EXPECT_NEAR(c.centre.x(), 1.0, 0.3);
  EXPECT_NEAR(c.centre.y(), 0.5, 0.3);
  EXPECT_NEAR(std::abs(c.normal.z()), 1.0, 0.05);
  ASSERT_TRUE(c.view.has_value());
  EXPECT_EQ(c.view->stamp, 1000);
  keeper.observe(2000, thermalFrame(rig, close, discs), &rgb, close, scan);
  EXPECT_EQ(keeper.candidates()[0].view->stamp, 2000) << "frontal and closer: replaced";
  keeper.observe(3000, thermalFrame(rig, far, discs), &rgb, far, scan);
  EXPECT_EQ(keeper.candidates()[0].view->stamp, 2000) << "farther: kept";
  EXPECT_EQ(keeper.viewsReplaced(), 1u);
  EXPECT_EQ(keeper.framesLooked(), 3u);
  ASSERT_TRUE(keeper.candidates()[0].view->rgb.has_value());

  // The anomaly the map found there: its crop from the close frame, its spot temperature read there.
  Anomaly a;
  a.id = 1;
  a.kind = "hot";
  a.centroid = {1.0, 0.5, kWallZ};
  a.boxMin = {0.65, 0.15, kWallZ - 0.03};
  a.boxMax = {1.35, 0.85, kWallZ + 0.03};
  a.normal = {0, 0, -1};
  a.voxels = 0;
  std::vector<MapPoint> points;
  std::vector<int> anomalyOf;
  for (const glm::vec4& p : scan)
    if (std::hypot(double(p.x) - 1.0, double(p.y) - 0.5) <= 0.35) {
      MapPoint m;
      m.position = {p.x, p.y, p.z};
      points.push_back(m);
      anomalyOf.push_back(1);
      ++a.voxels;
    }
  a.areaM2 = a.voxels * 0.0025;
  const std::vector<AnomalyEvidence> e = anomalyEvidence(keeper, {a}, points, anomalyOf);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].stamp, 2000);
  EXPECT_NEAR(e[0].spotC, 45.0, 1e-4);
  EXPECT_NEAR(e[0].distanceM, kWallZ - 2.5, 1e-6);
  EXPECT_NEAR(e[0].incidenceDeg, 0.0, 1e-6);
  EXPECT_GE(e[0].thermalRgb.cols, 480);
  EXPECT_FALSE(e[0].visibleRgb.empty());
  // An anomaly no kept view saw gets no pictures.
  Anomaly elsewhere = a;
  elsewhere.id = 2;
  elsewhere.centroid = {40, 40, kWallZ};
  elsewhere.boxMin = {39.8, 39.8, kWallZ};
  elsewhere.boxMax = {40.2, 40.2, kWallZ};
  EXPECT_TRUE(anomalyEvidence(keeper, {elsewhere}, points, anomalyOf).empty());
}

TEST(CameraEvidence, SunAndShadeOnOneWallAreNoCandidate) {
  const Rig rig = testRig();
  // The right half of the wall 15 K warmer (sunlit): a step, not an anomaly.
  EvidenceKeeper keeper(rig, everyFrame());
  const Eigen::Isometry3d T = poseAt({0, 0, 0});
  Image img = thermalFrame(rig, T, {});
  for (int y = 0; y < img.height; ++y)
    for (int x = img.width / 2; x < img.width; ++x) img.row<float>(y)[x] = 35.0f;
  keeper.observe(1, img, nullptr, T, wallScan());
  EXPECT_TRUE(keeper.candidates().empty());
}

TEST(CameraEvidence, MemoryStaysWithinItsCandidates) {
  const Rig rig = testRig();
  EvidenceConfig config = everyFrame();
  config.maxCandidates = 2;
  EvidenceKeeper keeper(rig, config);
  // Three hot spots of 8, 16 and 24 K: the two strongest are followed.
  const std::vector<Disc> discs{{{-2.0, -1.5}, 0.4, 28.0}, {{0.0, 1.5}, 0.4, 36.0}, {{2.0, -1.5}, 0.4, 44.0}};
  const Eigen::Isometry3d T = poseAt({0, 0, 0});
  keeper.observe(1, thermalFrame(rig, T, discs), nullptr, T, wallScan());
  ASSERT_EQ(keeper.candidates().size(), 2u);
  for (const EvidenceCandidate& c : keeper.candidates()) EXPECT_GT(c.centre.x(), -1.0) << "the weakest is dropped";
  const std::size_t perView = std::size_t(config.maxThermalPixels) * sizeof(float);
  EXPECT_LE(keeper.peakBytes(), 2 * perView);
  EXPECT_GT(keeper.bytes(), 0u);
}

}  // namespace
}  // namespace thermomap::host

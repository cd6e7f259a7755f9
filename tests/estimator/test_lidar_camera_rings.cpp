// Depth-discontinuity edges of a single spinning scan (rings of fixed elevation): a synthetic
// 64-beam scan of a 1.5 m wide slab 8 m in front of a wall. Along each ring the outline lies
// somewhere between the last return on the slab and the first on the wall; the per-ring edges
// put the sample half-way (no bias on average), while the near return itself sits inside the
// slab by half an azimuth step on average (several pixels for a camera at 0.2 deg steps).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "estimator/calib/lidar_camera.hpp"

namespace thermomap::estimator {
namespace {

constexpr double kSlabX = 8, kWallX = 20, kLeftY = 0.5, kRightY = -1.0;  // slab: x = 8, -1 <= y <= 0.5
constexpr double kStepDeg = 0.2;

// Rings from -8 to +8 deg (0.25 deg apart), each starting at its own azimuth phase (as lasers fire staggered).
std::vector<Eigen::Vector3f> spinningScan(bool rings) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> phase(0, kStepDeg), elevation(-8, 8);
  std::vector<Eigen::Vector3f> cloud;
  for (int ring = 0; ring < 64; ++ring) {
    const double ph = phase(rng);
    for (double az = -30 + ph; az < 30; az += kStepDeg) {
      const double el = (rings ? -8 + 16.0 * ring / 63 : elevation(rng)) * M_PI / 180;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az * M_PI / 180), std::cos(el) * std::sin(az * M_PI / 180),
                              std::sin(el));
      const double tSlab = kSlabX / d.x(), y = tSlab * d.y();
      cloud.push_back(((y >= kRightY && y <= kLeftY) ? tSlab : kWallX / d.x()) * d.cast<float>());
    }
  }
  return cloud;
}

struct Outline {
  int samples = 0;
  double meanOutward = 0;  // m, positive: outside the slab
};

// Edge samples on the slab's two vertical outlines, their mean offset outwards.
Outline slabOutline(const std::vector<EdgePoint>& edges) {
  Outline o;
  for (const EdgePoint& e : edges) {
    if (std::abs(e.point.x() - kSlabX) > 0.2) continue;
    const double y = e.point.y();
    const double out = std::abs(y - kLeftY) < 0.1 ? y - kLeftY
                       : std::abs(y - kRightY) < 0.1 ? kRightY - y
                                                                : std::numeric_limits<double>::quiet_NaN();
    if (std::isnan(out)) continue;
    EXPECT_GT(std::abs(e.direction.z()), 0.95) << "the outline is vertical";
    o.meanOutward += out;
    ++o.samples;
  }
  if (o.samples) o.meanOutward /= o.samples;
  return o;
}

TEST(SpinningScanEdges, OutlinesSitHalfWayToTheBackgroundAlongEachRing) {
  LidarEdgeOptions o;
  o.intensityEdges = false;
  const std::vector<Eigen::Vector3f> scan = spinningScan(true);
  const double step = kSlabX * kStepDeg * M_PI / 180;  // 2.8 cm at the slab

  const Outline perRing = slabOutline(extractLidarEdges(scan, o));
  EXPECT_GE(perRing.samples, 120) << "both outlines, (nearly) every ring";
  EXPECT_LT(std::abs(perRing.meanOutward), 0.15 * step) << perRing.meanOutward;

  o.ringEdges = false;  // the range image: the near return itself
  const Outline nearReturn = slabOutline(extractLidarEdges(scan, o));
  EXPECT_GE(nearReturn.samples, 100);
  EXPECT_LT(nearReturn.meanOutward, -0.3 * step) << "inside the slab by about half a step: " << nearReturn.meanOutward;
}

TEST(SpinningScanEdges, CloudsWithoutRingsUseTheRangeImage) {
  // Elevations spread continuously (an accumulated or non-repetitive scan): no ring structure,
  // the same range-image edges with ringEdges on or off.
  LidarEdgeOptions o;
  o.intensityEdges = false;
  const std::vector<Eigen::Vector3f> scan = spinningScan(false);
  const std::vector<EdgePoint> a = extractLidarEdges(scan, o);
  o.ringEdges = false;
  const std::vector<EdgePoint> b = extractLidarEdges(scan, o);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].point, b[i].point);
}

}  // namespace
}  // namespace thermomap::estimator

// The map's gravity direction (host/gravity_error.hpp) on synthetic poses with a known tilt, and
// its place in summary.json's accuracy.
#include <gtest/gtest.h>

#include <cmath>

#include "host/gravity_error.hpp"
#include "host/map_eval.hpp"

namespace thermomap {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d pose(double yaw, double pitch, double roll, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

// A turning, rocking walk at 10 Hz over `seconds`.
Trajectory walk(double seconds) {
  Trajectory t;
  for (int k = 0; k <= int(seconds * 10); ++k) {
    const double s = k / 10.0;
    t.append(fromSeconds(100 + s), pose(0.4 * s, 0.1 * std::sin(s), 0.05 * std::cos(2 * s), Eigen::Vector3d(s, std::sin(s), 1.4)));
  }
  return t;
}

// The estimate's world: turned by `yaw` about z and tilted by `tiltDeg` about a horizontal axis,
// from the stamp `from` on (before it, by `earlyTiltDeg`).
Trajectory tilted(const Trajectory& truth, double yaw, double tiltDeg, double earlyTiltDeg = 0, Nanoseconds from = 0) {
  Trajectory out;
  for (const StampedPose& p : truth.poses()) {
    const double deg = p.stamp < from ? earlyTiltDeg : tiltDeg;
    Eigen::Isometry3d T_est_truth = Eigen::Isometry3d::Identity();
    T_est_truth.linear() = (Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d(0.6, 0.8, 0)) *
                            Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())).toRotationMatrix();
    T_est_truth.translation() = Eigen::Vector3d(3, -2, 0.5);
    out.append(p.stamp, T_est_truth * p.T);
  }
  return out;
}

TEST(GravityError, IsTheTiltOfTheEstimatesWorldWhateverItsYaw) {
  const Trajectory truth = walk(30);
  for (const double yaw : {0.0, 1.0, -2.5}) {
    const std::optional<host::GravityError> e = host::gravityError(tilted(truth, yaw, 0.25), truth);
    ASSERT_TRUE(e);
    EXPECT_NEAR(e->meanDeg, 0.25, 1e-9);
    EXPECT_NEAR(e->maxDeg, 0.25, 1e-9);
    EXPECT_EQ(e->poses, 101u);  // 20.0 s to 30.0 s at 10 Hz
  }
  // A level world with only a yaw between them: none.
  EXPECT_NEAR(host::gravityError(tilted(truth, 0.7, 0), truth)->maxDeg, 0, 1e-9);
}

TEST(GravityError, CountsOnlyThePosesAfterTheConvergenceTime) {
  const Trajectory truth = walk(30);
  // Tilted by 1 deg for the first 20 s (the filter converging), by 0.03 deg afterwards.
  const Trajectory estimate = tilted(truth, 0.3, 0.03, 1.0, fromSeconds(120));
  EXPECT_NEAR(host::gravityError(estimate, truth)->meanDeg, 0.03, 1e-9);
  EXPECT_NEAR(host::gravityError(estimate, truth, 10)->meanDeg, (100 * 1.0 + 101 * 0.03) / 201, 1e-9);
  // Nothing after 20 s: no figure.
  EXPECT_FALSE(host::gravityError(tilted(walk(15), 0, 0.1), walk(15)));
  EXPECT_FALSE(host::gravityError(estimate, Trajectory()));
}

TEST(GravityError, IsInTheAccuracyJsonAndNullWithoutAFigure) {
  host::Accuracy a;
  EXPECT_TRUE(host::accuracyJson(a).at("gravity_error_deg").is_null());
  a.gravityErrorDeg = 0.031;
  EXPECT_DOUBLE_EQ(host::accuracyJson(a).at("gravity_error_deg").get<double>(), 0.031);
}

}  // namespace
}  // namespace thermomap

// Gravity on a simulated minute of walking: the static start cannot tell the accelerometer bias
// from a tilt, so the first pose's frame leans by the bias over g; as the rig turns the filter
// separates them, and the trajectory levelled by its final gravity estimate (what the mapper
// exports) has world up where the truth has it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "estimator/lio_runner.hpp"

namespace thermomap {
namespace {

using drivers::sim::Simulator;

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

struct GravityFigures {
  double firstDeg = 0;     // W's tilt at the first pose
  double filterDeg = 0;    // the filter's gravity at each scan after 20 s, mean
  double levelledDeg = 0;  // the trajectory levelled by the final estimate, after 20 s, mean
  int poses = 0;
};

GravityFigures gravityFigures(const char* scene) {
  const Simulator sim(test::lioSimOptions(scene, defaultRig().lidar.model, 60));
  const auto seconds = [&](Nanoseconds t) { return toSeconds(t - sim.options().startStamp); };
  const auto truthUp = [&](Nanoseconds t) {
    return Eigen::Vector3d(sim.T_W_I(seconds(t)).linear().transpose() * Eigen::Vector3d::UnitZ());
  };
  GravityFigures f;
  bool first = true;
  Eigen::Matrix3d levelling = Eigen::Matrix3d::Identity();
  const test::LioRun run = test::runLio(sim, {}, {}, [&](const estimator::Odometry& lio, const estimator::ScanResult& r) {
    if (first) f.firstDeg = angleDeg(r.T_W_I.linear().transpose() * Eigen::Vector3d::UnitZ(), truthUp(r.stamp));
    first = false;
    levelling = lio.levelling();
    if (seconds(r.stamp) >= 20) f.filterDeg += angleDeg(-(r.T_W_I.linear().transpose() * lio.state().g), truthUp(r.stamp));
  });
  for (const StampedPose& p : run.estimate.poses()) {
    if (seconds(p.stamp) < 20) continue;
    f.levelledDeg += angleDeg((levelling * p.T.linear()).transpose() * Eigen::Vector3d::UnitZ(), truthUp(p.stamp));
    ++f.poses;
  }
  f.filterDeg /= std::max(1, f.poses);
  f.levelledDeg /= std::max(1, f.poses);
  std::printf("%s: first pose tilted %.4f deg; after 20 s the filter's gravity %.4f deg, levelled %.4f deg (%d scans); ATE %.4f m\n",
              scene, f.firstDeg, f.filterDeg, f.levelledDeg, f.poses, run.eval.ateRmse);
  return f;
}

TEST(LioGravity, PlazaLevelledWithinFiveHundredthsOfADegree) {
  const GravityFigures f = gravityFigures("plaza");
  EXPECT_EQ(f.poses, 400);  // 20 s to 60 s at 10 Hz
  // The simulated accelerometer bias (3e-2 m/s^2 per axis) leans the first frame: what is corrected.
  EXPECT_GT(f.firstDeg, 0.06);
  EXPECT_LT(f.levelledDeg, 0.05);
}

TEST(LioGravity, HallLevelledBetterThanTheFirstFrame) {
  // The hall's narrow views give the scan poses centimetre-scale wander, which the bias and
  // gravity still partly take up: better than the first frame, short of the plaza.
  const GravityFigures f = gravityFigures("hall");
  EXPECT_GT(f.firstDeg, 0.06);
  EXPECT_LT(f.levelledDeg, 0.065);
}

}  // namespace
}  // namespace thermomap

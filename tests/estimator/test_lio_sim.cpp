// The odometry on simulated walks with the simulator's noise on: accuracy bounds on both scenes
// and both LiDAR models, deskew demonstrably matters, clear failure from a moving start.
// THERMOMAP_LIO_DURATION=60 runs the sequences at the full length.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "core/error.hpp"
#include "estimator/lio_runner.hpp"

namespace thermomap {
namespace {

using drivers::sim::Simulator;

double envDuration(double fallback) {
  const char* v = std::getenv("THERMOMAP_LIO_DURATION");
  return v ? std::atof(v) : fallback;
}

void report(const std::string& name, const test::LioRun& run) {
  std::printf("%s: scans %d, ATE %.4f m (max %.4f), rot %.3f deg, drift %.3f %% over %.1f m, median %.2f ms, degenerate %d\n",
              name.c_str(), run.scans, run.eval.ateRmse, run.eval.ateMax, run.eval.rotationRmseDeg, run.eval.driftPercent,
              run.eval.pathLength, test::median(run.ms), run.degenerate);
  for (const auto& [k, v] : run.skipped) std::printf("  skipped %s: %llu\n", k.c_str(), static_cast<unsigned long long>(v));
}

struct Case {
  const char* scene;
  LidarModel lidar;
};

class LioAccuracy : public ::testing::TestWithParam<Case> {};

TEST_P(LioAccuracy, AteBelowFiveCentimetres) {
  const Case c = GetParam();
  const Simulator sim(test::lioSimOptions(c.scene, c.lidar, envDuration(12)));
  const test::LioRun run = test::runLio(sim);
  report(std::string(c.scene) + " " + lidarModelName(c.lidar), run);
  // Every scan after the initialisation window gives a pose.
  EXPECT_GE(run.scans, sim.frameCount(drivers::sim::Sensor::Lidar) - 11);
  EXPECT_GT(run.eval.pathLength, 8.0);
  EXPECT_LT(run.eval.ateRmse, 0.05);
  EXPECT_LT(run.eval.driftPercent, 0.3);
  EXPECT_LT(run.eval.rotationRmseDeg, 0.5);
  // Walking close along the hall facade the Avia sees one wall and the ground: a few scans are
  // rightly flagged (x along the wall is barely constrained); elsewhere none are.
  EXPECT_LE(run.degenerate, run.scans / 10);
  EXPECT_EQ(run.skipped.size(), 1u);  // only the scans during the initialisation window
}

INSTANTIATE_TEST_SUITE_P(Sequences, LioAccuracy,
                         ::testing::Values(Case{"plaza", LidarModel::Avia}, Case{"plaza", LidarModel::Spinning32},
                                           Case{"hall", LidarModel::Avia}, Case{"hall", LidarModel::Spinning32}),
                         [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.scene) + "_" + lidarModelName(p.param.lidar); });

TEST(LioSim, WithoutDeskewTheErrorIsClearlyLarger) {
  const Simulator sim(test::lioSimOptions("plaza", LidarModel::Avia, envDuration(12)));
  const test::LioRun on = test::runLio(sim);
  estimator::OdometryOptions off;
  off.deskew = false;
  const test::LioRun raw = test::runLio(sim, off);
  report("deskew on", on);
  report("deskew off", raw);
  EXPECT_GT(raw.eval.ateRmse, 3 * on.eval.ateRmse);
}

TEST(LioSim, MovingStartIsAClearError) {
  drivers::sim::SimOptions o = test::lioSimOptions("plaza", LidarModel::Avia, 3);
  o.staticStart = 0;
  const Simulator sim(o);
  try {
    test::runLio(sim);
    FAIL() << "no error from a moving start";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rig moved during IMU initialisation"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace thermomap

namespace thermomap {
namespace {

TEST(LioSim, EstimatesTheExtrinsicWhenAskedTo) {
  // The odometry is given a LiDAR-IMU extrinsic that is off by 1 deg and 3 cm.
  const Simulator sim(test::lioSimOptions("plaza", LidarModel::Spinning32, envDuration(12)));
  Rig wrong = sim.rig();
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  delta.linear() = Eigen::AngleAxisd(1.0 * M_PI / 180, Eigen::Vector3d(0.3, -0.5, 1).normalized()).toRotationMatrix();
  delta.translation() = Eigen::Vector3d(0.02, -0.015, 0.015);
  wrong.lidar.T_I_L = sim.rig().lidar.T_I_L * delta;
  estimator::OdometryOptions fixed, estimated;
  estimated.estimateExtrinsic = true;
  Eigen::Isometry3d final = Eigen::Isometry3d::Identity();
  const auto runWith = [&](const estimator::OdometryOptions& o) {
    estimator::Odometry lio(wrong, o);
    const std::vector<ImuSample>& imu = sim.imu();
    std::size_t next = 0;
    Trajectory estimate;
    for (int k = 0; k < sim.frameCount(drivers::sim::Sensor::Lidar); ++k) {
      PointCloud scan = sim.lidarScan(k);
      scan.stamp -= sim.rig().lidar.timeOffset;
      while (next < imu.size() && imu[next].stamp <= scan.stamp + 100'000'000) lio.addImu(imu[next++]);
      lio.addScan(scan);
      while (auto r = lio.process()) estimate.append(r->stamp, r->T_W_I);
    }
    final.linear() = lio.state().R_IL;
    final.translation() = lio.state().p_IL;
    return evaluateTrajectory(estimate, test::truthOf(sim));
  };
  const TrajectoryEvaluation off = runWith(fixed);
  const TrajectoryEvaluation on = runWith(estimated);
  const Eigen::Isometry3d error = sim.rig().lidar.T_I_L.inverse() * final;
  std::printf("wrong extrinsic: ATE %.4f m fixed, %.4f m estimated; extrinsic error left %.4f m, %.3f deg\n", off.ateRmse, on.ateRmse,
              error.translation().norm(), Eigen::AngleAxisd(error.linear()).angle() * 180 / M_PI);
  EXPECT_LT(on.ateRmse, 0.05);
  EXPECT_LT(on.ateRmse, 1.1 * off.ateRmse);
  // The rotation is well observable on a hand-held walk (1 deg -> ~0.02 deg); the translation
  // only weakly in 12 s, but it must not get worse.
  EXPECT_LT(Eigen::AngleAxisd(error.linear()).angle() * 180 / M_PI, 0.2);
  EXPECT_LT(error.translation().norm(), delta.translation().norm());
}

}  // namespace
}  // namespace thermomap

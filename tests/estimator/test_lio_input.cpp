// Bad input is skipped and counted by reason, never a crash or a jump; degeneracy is flagged
// when the scene cannot constrain the pose; poses at any time inside the processed window.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "estimator/lio_runner.hpp"

namespace thermomap {
namespace {

using drivers::sim::Simulator;

TEST(LioInput, EveryKindOfBadInputIsSkippedAndCounted) {
  const Simulator sim(test::lioSimOptions("plaza", LidarModel::Avia, 8));
  estimator::Odometry lio(sim.rig());
  const std::vector<ImuSample>& imu = sim.imu();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t next = 0;
  auto feedImuUntil = [&](Nanoseconds end) {
    for (; next < imu.size() && imu[next].stamp <= end; ++next) {
      if (next >= 1200 && next < 1230) continue;  // a 150 ms gap at 6 s
      lio.addImu(imu[next]);
      if (next == 700) lio.addImu(imu[next]);      // duplicated stamp
      if (next == 710) lio.addImu(imu[next - 5]);  // out of order
      if (next == 720) {
        ImuSample bad = imu[next];
        bad.stamp += 1;
        bad.accel.x() = nan;
        lio.addImu(bad);  // NaN
      }
    }
  };
  Trajectory estimate;
  double fastest = 0;  // m/s between consecutive results: a jump shows as an impossible speed
  auto drain = [&] {
    while (auto r = lio.process()) {
      if (!estimate.empty()) {
        const double d = (r->T_W_I.translation() - estimate.poses().back().T.translation()).norm();
        fastest = std::max(fastest, d / toSeconds(r->stamp - estimate.poses().back().stamp));
      }
      estimate.append(r->stamp, r->T_W_I);
    }
  };
  const int scans = sim.frameCount(drivers::sim::Sensor::Lidar);
  PointCloud previous;
  for (int k = 0; k < scans; ++k) {
    PointCloud scan = sim.lidarScan(k);
    scan.stamp -= sim.rig().lidar.timeOffset;
    if (k == 30) scan.points.clear(), scan.intensity.clear(), scan.timeOffset.clear();  // empty
    if (k == 31)
      for (int i = 0; i < 7; ++i) scan.points[static_cast<std::size_t>(i * 100)].y() = std::numeric_limits<float>::quiet_NaN();
    if (k == 33)
      for (auto& p : scan.points) p.z() = std::numeric_limits<float>::infinity();  // no valid point
    if (k == 35) scan.timeOffset.pop_back();  // malformed
    feedImuUntil(scan.stamp + 100'000'000);
    lio.addScan(scan);
    if (k == 32) lio.addScan(scan);      // duplicated
    if (k == 36) lio.addScan(previous);  // out of order
    drain();
    if (k == 38) {
      PointCloud stale = sim.lidarScan(k);  // starts inside the scan already processed
      stale.stamp += 50'000'000 - sim.rig().lidar.timeOffset;
      lio.addScan(stale);
      drain();
    }
    previous = scan;
  }
  feedImuUntil(imu.back().stamp);
  drain();
  const auto& s = lio.skipped();
  const auto count = [&](const std::string& reason) { return s.count(reason) ? s.at(reason) : 0; };
  EXPECT_EQ(count("imu_duplicate_stamp"), 1u);
  EXPECT_EQ(count("imu_out_of_order"), 1u);
  EXPECT_EQ(count("imu_nonfinite"), 1u);
  EXPECT_EQ(count("imu_gap"), 1u);
  EXPECT_EQ(count("scan_during_imu_gap"), 3u);  // the scans that overlap the gap
  EXPECT_EQ(count("scan_no_valid_points"), 2u);  // the empty one and the all-infinite one
  EXPECT_EQ(count("lidar_nonfinite_points"), 7u + sim.lidarScan(33).size());
  EXPECT_EQ(count("scan_duplicate_stamp"), 1u);
  EXPECT_EQ(count("scan_out_of_order"), 1u);
  EXPECT_EQ(count("scan_malformed"), 1u);
  EXPECT_EQ(count("scan_older_than_state"), 1u);
  EXPECT_EQ(count("scan_before_imu_init"), 10u);
  EXPECT_EQ(s.size(), 12u) << "an unexpected reason";
  // The rest went on normally: no jump, accuracy as without the faults.
  EXPECT_EQ(static_cast<int>(estimate.size()), scans - 10 - 3 - 2 - 1);
  EXPECT_LT(fastest, 2.0);  // the walk peaks at ~1.5 m/s
  const TrajectoryEvaluation e = evaluateTrajectory(estimate, test::truthOf(sim));
  std::printf("with every fault: ATE %.4f m over %d poses\n", e.ateRmse, e.matched);
  EXPECT_LT(e.ateRmse, 0.05);
}

TEST(LioInput, GroundOnlyScansAreFlaggedDegenerateAndTheImuCarriesTheRest) {
  const Simulator sim(test::lioSimOptions("plaza", LidarModel::Avia, 6));
  // Keep only the returns from the ground (a horizontal surface at z = 0, found by casting each
  // point's ray again): z, roll and pitch stay observable; x, y and yaw do not.
  const auto groundOnly = [&](int k, PointCloud& scan) {
    const double t0 = sim.frameTime(drivers::sim::Sensor::Lidar, k);
    PointCloud kept;
    kept.stamp = scan.stamp;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Eigen::Isometry3d T_S_L = sim.T_S_sensor(drivers::sim::Sensor::Lidar, t0 + scan.timeOffset[i] * 1e-9);
      const Eigen::Vector3d dir = T_S_L.linear() * scan.points[i].cast<double>().normalized();
      const drivers::sim::Hit hit = sim.setup().scene.intersect(T_S_L.translation(), dir, 200.0);
      if (!hit.valid() || hit.normal.z() < 0.99 || std::abs(hit.point.z()) > 0.05) continue;
      kept.points.push_back(scan.points[i]);
      kept.intensity.push_back(scan.intensity[i]);
      kept.timeOffset.push_back(scan.timeOffset[i]);
    }
    scan = kept;
  };
  int results = 0, flagged = 0, threeWeak = 0, weakDirections = 0;
  double worstHeight = 0;
  const test::LioRun run = test::runLio(sim, {}, groundOnly, [&](const estimator::Odometry&, const estimator::ScanResult& r) {
    ++results;
    flagged += r.degenerate ? 1 : 0;
    threeWeak += r.degenerateDirections == 3 ? 1 : 0;
    weakDirections = std::max(weakDirections, r.degenerateDirections);
    const Eigen::Isometry3d T = sim.T_W_I(toSeconds(r.stamp - sim.options().startStamp));
    worstHeight = std::max(worstHeight, std::abs(T.translation().z() - r.T_W_I.translation().z()));
  });
  ASSERT_GT(results, 40);
  // Every scan with a map to match against is degenerate, in the three unobservable directions.
  EXPECT_GE(flagged, results - 1);
  EXPECT_EQ(weakDirections, 3);
  EXPECT_GT(threeWeak, results * 3 / 4);
  EXPECT_LT(worstHeight, 0.03);       // the ground still fixes the height
  EXPECT_LT(run.eval.ateMax, 0.5);    // x, y follow the IMU: drifting, but no jump
}

TEST(LioInput, PoseAtAnyTimeInsideTheProcessedWindow) {
  const Simulator sim(test::lioSimOptions("hall", LidarModel::Spinning32, 5));
  double worst = 0;
  int checked = 0, outside = 0;
  test::runLio(sim, {}, {}, [&](const estimator::Odometry& lio, const estimator::ScanResult& r) {
    for (Nanoseconds dt : {-95'000'000LL, -52'500'001LL, -2'500'000LL}) {
      const auto T = lio.poseAt(r.stamp + dt);
      if (!T) continue;
      const Eigen::Isometry3d truth = sim.T_W_I(toSeconds(r.stamp + dt - sim.options().startStamp));
      worst = std::max(worst, (truth.translation() - T->translation()).norm());
      ++checked;
    }
    outside += lio.poseAt(r.stamp + 1'000'000) ? 0 : 1;  // after the state: none
  });
  EXPECT_GT(checked, 3 * 35);
  EXPECT_EQ(outside, checked / 3);
  EXPECT_LT(worst, 0.02);
}

}  // namespace
}  // namespace thermomap

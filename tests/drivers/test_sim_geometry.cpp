// Noise-free geometry truth: LiDAR points lie on the scene at the pose of their own timestamp
// (and not at the scan-end pose: the motion distortion is real), and the IMU integrates to the
// true trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "drivers/sim/simulator.hpp"
#include "drivers/sim_fixture.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;

namespace {

struct Distances {
  double max = 0, median = 0;
  double fractionOnSurface = 0;  // within 1e-4 m
};

Distances surfaceDistances(const Simulator& sim, const PointCloud& cloud, bool atScanEnd) {
  const Scene& scene = sim.setup().scene;
  std::vector<double> d;
  const Nanoseconds scanStart = cloud.stamp - sim.options().startStamp - sim.rig().lidar.timeOffset;
  const double tEnd = toSeconds(scanStart) + 1.0 / sim.rig().lidar.rateHz;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double t = atScanEnd ? tEnd : toSeconds(scanStart + cloud.timeOffset[i]);
    d.push_back(scene.distanceToSurface(sim.T_S_sensor(Sensor::Lidar, t) * cloud.points[i].cast<double>()));
  }
  Distances out;
  out.max = *std::max_element(d.begin(), d.end());
  out.fractionOnSurface = static_cast<double>(std::count_if(d.begin(), d.end(), [](double v) { return v < 1e-4; })) /
                          static_cast<double>(d.size());
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  out.median = d[d.size() / 2];
  return out;
}

void checkScans(const std::string& scene, LidarModel model) {
  const Simulator sim(test::noiseFreeOptions(scene, model, 3.0));
  ASSERT_EQ(sim.frameCount(Sensor::Lidar), 30);
  for (int k : {2, 17, 29}) {
    const PointCloud cloud = sim.lidarScan(k);
    SCOPED_TRACE(scene + " scan " + std::to_string(k));
    ASSERT_GT(cloud.size(), 10000u);
    EXPECT_EQ(cloud.stamp, sim.recordedStamp(Sensor::Lidar, sim.frameTime(Sensor::Lidar, k)));
    const std::uint32_t lastOffset = *std::max_element(cloud.timeOffset.begin(), cloud.timeOffset.end());
    EXPECT_GT(lastOffset, 95'000'000u);  // points spread over the whole 100 ms scan
    EXPECT_LT(lastOffset, 100'000'000u);
    EXPECT_EQ(cloud.ring.empty(), model == LidarModel::Avia);

    const Distances own = surfaceDistances(sim, cloud, false);
    EXPECT_LT(own.max, 1e-4) << "a point is off the surface at the pose of its own timestamp";
    const Distances end = surfaceDistances(sim, cloud, true);
    EXPECT_LT(end.fractionOnSurface, 0.2) << "the scan-end pose explains the points: no motion distortion";
    EXPECT_GT(end.median, 0.01);
  }
}

}  // namespace

TEST(SimLidar, AviaPointsLieOnTheSurfaceAtTheirOwnTimestamp) { checkScans("plaza", LidarModel::Avia); }
TEST(SimLidar, SpinningPointsLieOnTheSurfaceAtTheirOwnTimestamp) { checkScans("hall", LidarModel::Spinning32); }

TEST(SimLidar, RosetteCoversTheFieldOfView) {
  const Simulator sim(test::noiseFreeOptions("hall", LidarModel::Avia, 1.0));
  const PointCloud cloud = sim.lidarScan(3);
  double maxAz = 0, maxEl = 0;
  for (const Eigen::Vector3f& p : cloud.points) {
    maxAz = std::max(maxAz, std::abs(std::atan2(double{p.y()}, double{p.x()})));
    maxEl = std::max(maxEl, std::abs(std::atan2(double{p.z()}, double{p.x()})));
  }
  EXPECT_NEAR(maxAz * 2 * 180 / M_PI, 70.4, 1.5);
  EXPECT_NEAR(maxEl * 2 * 180 / M_PI, 77.2, 1.5);
  // ~240k points/s less sky and out-of-range returns.
  EXPECT_GT(cloud.size(), 15000u);
  EXPECT_LE(cloud.size(), 24000u);
}

TEST(SimLidar, LongRangeReturnsFromTheFarWall) {
  const Simulator sim(test::noiseFreeOptions("hall", LidarModel::Spinning32, 1.0));
  const PointCloud cloud = sim.lidarScan(0);
  double maxRange = 0;
  for (const Eigen::Vector3f& p : cloud.points) maxRange = std::max(maxRange, double{p.norm()});
  EXPECT_GT(maxRange, 60.0);
  EXPECT_LE(maxRange, 200.0);
}

TEST(SimLidar, RangeNoiseHasTheConfiguredSigma) {
  drivers::sim::SimOptions o = test::noiseFreeOptions("plaza", LidarModel::Avia, 1.0);
  o.noiseFree = false;
  o.rig.lidar.returns.mixedProbability = 0;  // range noise alone: mixed points lie off every surface
  const Simulator noisy(o);
  const PointCloud cloud = noisy.lidarScan(4);
  const Nanoseconds start = cloud.stamp - o.startStamp;
  double sum2 = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double d = noisy.setup().scene.distanceToSurface(
        noisy.T_S_sensor(Sensor::Lidar, toSeconds(start + cloud.timeOffset[i])) * cloud.points[i].cast<double>());
    sum2 += d * d;
  }
  // The distance to the nearest surface is at most the range error (less at grazing angles).
  const double rms = std::sqrt(sum2 / static_cast<double>(cloud.size()));
  EXPECT_GT(rms, 0.005);
  EXPECT_LT(rms, o.rig.lidar.rangeNoise * 1.1);
}

TEST(SimImu, IntegrationFromTheTrueInitialStateFollowsTheTruth) {
  const Simulator sim(test::noiseFreeOptions("plaza", LidarModel::Avia, 10.0));
  const std::vector<ImuSample>& imu = sim.imu();
  ASSERT_EQ(imu.size(), 2001u);
  EXPECT_EQ(imu[1].stamp - imu[0].stamp, 5'000'000);
  const Eigen::Vector3d g(0, 0, -9.81);
  Eigen::Quaterniond q(sim.T_W_I(0).linear());
  Eigen::Vector3d p = sim.T_W_I(0).translation(), v = sim.velocityW(0);
  // RK4 over pairs of samples (step 10 ms; the middle sample is the half-step).
  auto deriv = [&](const Eigen::Quaterniond& qq, const Eigen::Vector3d& vv, const ImuSample& s, Eigen::Vector4d& dq,
                   Eigen::Vector3d& dv, Eigen::Vector3d& dp) {
    const Eigen::Quaterniond w(0, s.gyro.x(), s.gyro.y(), s.gyro.z());
    dq = 0.5 * (qq * w).coeffs();
    dv = qq * s.accel + g;
    dp = vv;
  };
  double worst = 0, worstAngle = 0;
  for (std::size_t k = 0; k + 2 < imu.size(); k += 2) {
    const double h = toSeconds(imu[k + 2].stamp - imu[k].stamp);
    Eigen::Vector4d dq[4];
    Eigen::Vector3d dv[4], dp[4];
    auto stepped = [&](int i, double f) {
      Eigen::Quaterniond qq;
      qq.coeffs() = q.coeffs() + f * h * dq[i];
      return qq.normalized();
    };
    deriv(q, v, imu[k], dq[0], dv[0], dp[0]);
    deriv(stepped(0, 0.5), v + 0.5 * h * dv[0], imu[k + 1], dq[1], dv[1], dp[1]);
    deriv(stepped(1, 0.5), v + 0.5 * h * dv[1], imu[k + 1], dq[2], dv[2], dp[2]);
    deriv(stepped(2, 1.0), v + h * dv[2], imu[k + 2], dq[3], dv[3], dp[3]);
    q.coeffs() += h / 6 * (dq[0] + 2 * dq[1] + 2 * dq[2] + dq[3]);
    q.normalize();
    p += h / 6 * (dp[0] + 2 * dp[1] + 2 * dp[2] + dp[3]);
    v += h / 6 * (dv[0] + 2 * dv[1] + 2 * dv[2] + dv[3]);
    const Eigen::Isometry3d truth = sim.T_W_I(toSeconds(imu[k + 2].stamp - sim.options().startStamp));
    worst = std::max(worst, (p - truth.translation()).norm());
    worstAngle = std::max(worstAngle, Eigen::AngleAxisd(Eigen::Quaterniond(truth.linear()).inverse() * q).angle());
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(worstAngle, 1e-4);
  // The walk really moves and turns: it is not a trivially easy trajectory.
  EXPECT_GT((sim.T_W_I(10).translation() - sim.T_W_I(0).translation()).norm(), 5.0);
}

TEST(SimImu, TrajectoryIsAHandheldWalk) {
  const Simulator sim(test::noiseFreeOptions("hall", LidarModel::Avia, 60.0));
  double maxRate = 0, speedSum = 0;
  int n = 0;
  for (double t = 0; t < 60; t += 0.01, ++n) {
    maxRate = std::max(maxRate, sim.stateS(t).omega.norm());
    speedSum += sim.stateS(t).velocity.norm();
  }
  EXPECT_NEAR(speedSum / n, 1.25, 0.25);
  EXPECT_GT(maxRate * 180 / M_PI, 60.0);
  EXPECT_LT(maxRate * 180 / M_PI, 130.0);
  // W starts at the first IMU pose, gravity-aligned, heading along x.
  EXPECT_LT(sim.T_W_I(0).translation().norm(), 1e-12);
  EXPECT_NEAR(sim.T_W_I(0).linear().col(0).y(), 0.0, 1e-12);
}

TEST(SimLidar, GlassReturnsOnlyAtSteepIncidence) {
  const Simulator sim(test::noiseFreeOptions("hall", LidarModel::Spinning32, 2.0));
  const Scene& scene = sim.setup().scene;
  int glass = 0, grazingGlass = 0;
  for (int k : {0, 10, 19}) {
    const PointCloud cloud = sim.lidarScan(k);
    const Nanoseconds start = cloud.stamp - sim.options().startStamp - sim.rig().lidar.timeOffset;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Isometry3d T_S_L = sim.T_S_sensor(Sensor::Lidar, toSeconds(start + cloud.timeOffset[i]));
      const Eigen::Vector3d dir = T_S_L.linear() * cloud.points[i].cast<double>().normalized();
      const Hit hit = scene.intersect(T_S_L.translation(), dir, 1e4);
      ASSERT_TRUE(hit.valid());
      if (!scene.materialOf(hit).glass)
        continue;
      ++glass;
      if (std::abs(hit.normal.dot(dir)) < 0.5) ++grazingGlass;
    }
  }
  EXPECT_GT(glass, 100);
  EXPECT_EQ(grazingGlass, 0);
}

TEST(SimImu, StaticStartRestsThenEasesIntoTheWalk) {
  drivers::sim::SimOptions o = test::noiseFreeOptions("plaza", LidarModel::Avia, 6.0);
  o.staticStart = 2.0;
  o.rampDuration = 1.5;
  const Simulator sim(o);
  // At rest: no motion, and the IMU reads gravity only.
  EXPECT_LT((sim.T_W_I(1.9).translation() - sim.T_W_I(0).translation()).norm(), 1e-12);
  EXPECT_LT(sim.stateS(1.0).omega.norm() + sim.stateS(1.0).velocity.norm(), 1e-12);
  EXPECT_NEAR(sim.imu()[100].accel.norm(), 9.81, 1e-9);
  // Velocity and acceleration continuous through both ends of the ramp (finite differences of
  // the closed form stay bounded), and the walk at full speed afterwards.
  for (double t : {2.0, 3.5}) {
    const double h = 1e-6;
    EXPECT_LT((sim.stateS(t + h).velocity - sim.stateS(t - h).velocity).norm(), 1e-4) << t;
    EXPECT_LT((sim.stateS(t + h).acceleration - sim.stateS(t - h).acceleration).norm(), 1e-3) << t;
  }
  const drivers::sim::Simulator moving(test::noiseFreeOptions("plaza", LidarModel::Avia, 6.0));
  EXPECT_NEAR(sim.stateS(5.0).velocity.norm(), moving.stateS(5.0 - 2.75).velocity.norm(), 1e-9);
  EXPECT_GT(moving.stateS(0.0).velocity.norm(), 0.5);  // staticStart = 0: moving from the start
}

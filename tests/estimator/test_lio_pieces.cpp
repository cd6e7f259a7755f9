// The odometry's pieces: SO(3) helpers and Jacobians against numerical derivatives, the plane
// covariance against Monte Carlo, the voxel map's split and matching, downsampling, and IMU
// propagation against the simulator's exact (noise-free) IMU.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "drivers/sim/simulator.hpp"
#include "estimator/lio/downsample.hpp"
#include "estimator/lio/imu_propagation.hpp"
#include "estimator/lio/so3.hpp"
#include "estimator/lio/voxel_map.hpp"

namespace thermomap {
namespace {

using namespace estimator;

TEST(LioSo3, ExpLogRoundTripAndRodrigues) {
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(0.3, -0.2, 0.9), Eigen::Vector3d(1e-9, 2e-9, -1e-9), Eigen::Vector3d(0, 0, 3.1)}) {
    const Eigen::Matrix3d R = so3::exp(w);
    EXPECT_LT((R - Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()).norm(), 1e-12);
    EXPECT_LT((so3::log(R) - w).norm(), 1e-9) << w.transpose();
  }
  // Near pi the axis still comes back.
  const Eigen::Vector3d w = Eigen::Vector3d(1, 2, -2).normalized() * (M_PI - 1e-6);
  EXPECT_LT((so3::log(so3::exp(w)) - w).norm(), 1e-5);
  const Eigen::Vector3d a(1, 2, 3), b(-0.5, 0.1, 2);
  EXPECT_LT((so3::hat(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(LioSo3, RightJacobianMatchesNumericalDerivative) {
  const Eigen::Vector3d w(0.4, -0.7, 0.25);
  const double h = 1e-6;
  Eigen::Matrix3d numeric;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d::Unit(i) * h;
    // exp(w + d) = exp(w) exp(Jr d)  =>  Jr e_i = log(exp(w)^T exp(w + d)) / h
    numeric.col(i) = so3::log(so3::exp(w).transpose() * so3::exp(w + d)) / h;
  }
  EXPECT_LT((numeric - so3::rightJacobian(w)).norm(), 1e-5);
  EXPECT_LT((so3::rightJacobianInverse(w) * so3::rightJacobian(w) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((so3::rightJacobian(Eigen::Vector3d::Zero()) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(LioSo3, PointToPlaneJacobianMatchesNumericalDerivative) {
  // The update's row for a body point pI against plane n: r = n . (R exp(dtheta) pI + p) + d;
  // dr/dtheta = (pI x R^T n)^T, dr/dp = n^T.
  const Eigen::Matrix3d R = so3::exp(Eigen::Vector3d(0.2, 0.5, -1.0));
  const Eigen::Vector3d pI(3, -1, 2), n = Eigen::Vector3d(0.3, 0.4, 0.8).normalized();
  const auto r = [&](const Eigen::Vector3d& dth) { return n.dot(R * so3::exp(dth) * pI); };
  const Eigen::Vector3d analytic = pI.cross(R.transpose() * n);
  for (int i = 0; i < 3; ++i) {
    const double h = 1e-6;
    const double numeric = (r(Eigen::Vector3d::Unit(i) * h) - r(-Eigen::Vector3d::Unit(i) * h)) / (2 * h);
    EXPECT_NEAR(numeric, analytic(i), 1e-8);
  }
}

TEST(LioStatePropagation, ErrorStateJacobianMatchesPerturbedPropagation) {
  // Propagating a perturbed state must move it by F dx (first order), with F read from the
  // covariance propagation of a unit-direction P (noise off).
  NavState x;
  x.R = so3::exp(Eigen::Vector3d(0.1, -0.2, 0.7));
  x.v = Eigen::Vector3d(1.0, 0.3, -0.1);
  x.bg = Eigen::Vector3d(0.01, -0.02, 0.005);
  x.ba = Eigen::Vector3d(0.05, 0.02, -0.03);
  ImuSample a, b;
  a.stamp = 0, b.stamp = 5'000'000;
  a.gyro = Eigen::Vector3d(0.5, -0.3, 1.2), b.gyro = Eigen::Vector3d(0.6, -0.2, 1.1);
  a.accel = Eigen::Vector3d(0.4, 0.2, 9.9), b.accel = Eigen::Vector3d(0.5, 0.1, 9.7);
  const ImuNoise silent{0, 0, 0, 0};
  NavState x1 = x;
  propagate(x1, nullptr, a, b, silent);
  for (int i = 0; i < 18; ++i) {
    Eigen::Matrix<double, kStateDim, 1> dx = Eigen::Matrix<double, kStateDim, 1>::Zero();
    dx(i) = 1e-6;
    NavState y = x.plus(dx);
    propagate(y, nullptr, a, b, silent);
    const Eigen::Matrix<double, kStateDim, 1> moved = y.minus(x1) / 1e-6;
    StateCovariance P = StateCovariance::Zero();
    P(i, i) = 1;
    NavState z = x;
    propagate(z, &P, a, b, silent);
    // P = F e_i e_i^T F^T: its column i scaled by 1/F(i,i)... use the symmetric square root.
    const Eigen::Matrix<double, kStateDim, 1> Fcol = P.col(i) / std::sqrt(P(i, i));
    // Position terms of order dt^2 are left out of F by design; the rest agrees to first order.
    EXPECT_LT((moved - (moved.dot(Fcol) >= 0 ? Fcol : Eigen::Matrix<double, kStateDim, 1>(-Fcol))).norm(), 1e-3) << "state " << i;
  }
}

TEST(LioPlane, CovarianceMatchesMonteCarlo) {
  // 40 points on a 0.8 m patch of the plane z = 0.1 x, each with an anisotropic covariance.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> truth;
  for (int i = 0; i < 40; ++i) {
    const double x = u(rng), y = u(rng);
    truth.emplace_back(x, y, 0.1 * x);
  }
  Eigen::Matrix3d cov = Eigen::Vector3d(1e-4, 4e-4, 9e-4).asDiagonal();
  const Eigen::Matrix3d L = cov.llt().matrixL();
  std::vector<MapPoint> nominal;
  for (const auto& p : truth) nominal.push_back({p, cov});
  const Plane predicted = fitPlane(nominal, 1.0);
  ASSERT_TRUE(predicted.valid);
  const Eigen::Vector3d probe(1.0, 0.5, 0.1);  // off the patch: normal errors matter there
  double sum = 0, sum2 = 0;
  Eigen::Matrix3d normalScatter = Eigen::Matrix3d::Zero();
  const int trials = 3000;
  for (int t = 0; t < trials; ++t) {
    std::vector<MapPoint> pts;
    for (const auto& p : truth) pts.push_back({p + L * Eigen::Vector3d(g(rng), g(rng), g(rng)), cov});
    Plane f = fitPlane(pts, 1.0);
    if (f.normal.dot(predicted.normal) < 0) f.normal = -f.normal;
    const double d = f.normal.dot(probe - f.centre);
    sum += d, sum2 += d * d;
    const Eigen::Vector3d dn = f.normal - predicted.normal;
    normalScatter += dn * dn.transpose();
  }
  const double mcVar = sum2 / trials - (sum / trials) * (sum / trials);
  const double predictedVar = predicted.distanceVariance(probe);
  EXPECT_NEAR(predictedVar / mcVar, 1.0, 0.15) << predictedVar << " vs " << mcVar;
  normalScatter /= trials;
  EXPECT_NEAR(predicted.covNormal.trace() / normalScatter.trace(), 1.0, 0.15);
  // Points too far off one plane are not planar.
  std::vector<MapPoint> corner = nominal;
  for (const auto& p : truth) corner.push_back({Eigen::Vector3d(p.x() * 0.2 + 0.4, p.y(), p.x() + 0.4), cov});
  EXPECT_FALSE(fitPlane(corner, 0.0016).valid);
}

TEST(LioVoxelMap, SplitsACornerAndMatchesEachWall) {
  VoxelMapOptions o;
  o.voxelSize = 1.0;
  VoxelMap map(o);
  std::vector<MapPoint> points;
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e-6;
  // Floor z = 0 and wall x = 0.9 inside the root voxel [0, 1)^3.
  for (double a = 0.05; a < 1; a += 0.1)
    for (double b = 0.05; b < 0.85; b += 0.1) {
      points.push_back({Eigen::Vector3d(b, a, 0.001), cov});
      points.push_back({Eigen::Vector3d(0.9, a, b + 0.1), cov});
    }
  map.insert(points);
  EXPECT_EQ(map.rootVoxels(), 1u);
  EXPECT_GE(map.planes(), 4u);  // the root is not planar: its children are
  PlaneMatch m;
  const Eigen::Matrix3d query = Eigen::Matrix3d::Identity() * 1e-4;  // a 1 cm point
  ASSERT_TRUE(map.match(Eigen::Vector3d(0.2, 0.3, 0.021), query, 3.0, m));
  EXPECT_NEAR(std::abs(m.plane->normal.z()), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(m.residual), 0.020, 1e-4);
  EXPECT_NEAR(m.variance, 1e-4, 2e-6);  // the point's own variance dominates the plane's
  ASSERT_TRUE(map.match(Eigen::Vector3d(0.88, 0.7, 0.7), query, 3.0, m));
  EXPECT_NEAR(std::abs(m.plane->normal.x()), 1.0, 1e-6);
  // Beyond 3 sigma of the plane: rejected.
  EXPECT_FALSE(map.match(Eigen::Vector3d(0.2, 0.3, 0.04), query, 3.0, m));
  EXPECT_FALSE(map.match(Eigen::Vector3d(0.5, 0.5, 0.5), query, 3.0, m));
  // Far voxels are dropped.
  map.dropFarVoxels(Eigen::Vector3d(500, 0, 0));
  EXPECT_TRUE(map.empty());
}

TEST(LioVoxelMap, CapBoundsTheStoredPoints) {
  VoxelMapOptions o;
  VoxelMap map(o);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int scan = 0; scan < 50; ++scan) {
    std::vector<MapPoint> points;
    for (int i = 0; i < 2000; ++i) points.push_back({Eigen::Vector3d(u(rng), u(rng), 0.01), Eigen::Matrix3d::Identity() * 1e-6});
    map.insert(points);
  }
  // 100 root voxels of floor; each keeps at most the cap however many points arrive.
  EXPECT_EQ(map.rootVoxels(), 100u);
  EXPECT_EQ(map.planes(), 100u);
  EXPECT_LE(map.storedPoints(), 100u * static_cast<std::size_t>(o.maxPointsPerVoxel));
}

TEST(LioDownsample, OnePointPerCellNearestToTheCentre) {
  const std::vector<Eigen::Vector3d> pts = {{0.1, 0.1, 0.1}, {0.26, 0.24, 0.25}, {0.45, 0.1, 0.2}, {0.8, 0.1, 0.1}, {-0.2, 0, 0}};
  const std::vector<int> kept = voxelDownsample(pts, 0.5);
  EXPECT_EQ(kept, (std::vector<int>{1, 3, 4}));
}

TEST(LioStatePropagation, FollowsTheSimulatorsExactImu) {
  drivers::sim::SimOptions o;
  o.scene = "plaza";
  o.duration = 8;
  o.noiseFree = true;
  const drivers::sim::Simulator sim(o);
  const std::vector<ImuSample>& imu = sim.imu();
  NavState x;
  const std::size_t start = 300;  // 1.5 s: still at rest; the walk starts at 2 s
  const double t0 = toSeconds(imu[start].stamp - o.startStamp);
  x.stamp = imu[start].stamp;
  x.R = sim.T_W_I(t0).linear();
  x.p = sim.T_W_I(t0).translation();
  x.v = sim.velocityW(t0);
  StateCovariance P = StateCovariance::Identity() * 1e-6;
  double worst = 0, worstAngle = 0;
  for (std::size_t k = start; k + 1 < imu.size(); ++k) {
    propagate(x, &P, imu[k], imu[k + 1], ImuNoise::fromRig(o.rig.imu));
    const Eigen::Isometry3d T = sim.T_W_I(toSeconds(x.stamp - o.startStamp));
    worst = std::max(worst, (x.p - T.translation()).norm());
    worstAngle = std::max(worstAngle, so3::log(T.linear().transpose() * x.R).norm());
  }
  // 6.5 s of walking (> 6 m, turning at up to ~100 deg/s) by the mid-point rule at 200 Hz.
  EXPECT_GT((sim.T_W_I(8).translation() - sim.T_W_I(t0).translation()).norm(), 5.0);
  EXPECT_LT(worst, 0.02);
  EXPECT_LT(worstAngle, 2e-3);
  // The covariance grew and stayed symmetric positive definite.
  EXPECT_GT(P(idx::pos, idx::pos), 1e-6);
  EXPECT_LT((P - P.transpose()).norm(), 1e-9 * P.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<StateCovariance>(P).eigenvalues().minCoeff(), 0.0);
}

}  // namespace
}  // namespace thermomap

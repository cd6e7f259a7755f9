#include "estimator/lio/imu_propagation.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "estimator/lio/so3.hpp"

namespace thermomap::estimator {
namespace {

Eigen::Vector3d tilt(const Eigen::Vector2d& d) { return Eigen::Vector3d(d.x(), d.y(), 0); }

// The tilts d with Exp([d, 0]) from = to (both of one magnitude) by Gauss-Newton from d = 0;
// each step gains about the tilt's order of magnitude, so three reach double precision at the
// milliradians between the filter's iterates.
Eigen::Vector2d gravityTilt(const Eigen::Vector3d& to, const Eigen::Vector3d& from) {
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  for (int it = 0; it < 3; ++it) {
    const Eigen::Vector3d at = so3::exp(tilt(d)) * from;
    const Eigen::Matrix<double, 3, 2> J = gravityTangent(at);
    d += (J.transpose() * J).ldlt().solve(J.transpose() * (to - at));
  }
  return d;
}

}  // namespace

Eigen::Matrix<double, 3, 2> gravityTangent(const Eigen::Vector3d& g) {
  Eigen::Matrix<double, 3, 2> T;
  T.col(0) = -g.cross(Eigen::Vector3d::UnitX());
  T.col(1) = -g.cross(Eigen::Vector3d::UnitY());
  return T;
}

Eigen::Isometry3d NavState::pose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

NavState NavState::plus(const Eigen::Matrix<double, kStateDim, 1>& dx) const {
  NavState y = *this;
  y.R = so3::normalise(R * so3::exp(dx.segment<3>(idx::rot)));
  y.p += dx.segment<3>(idx::pos);
  y.v += dx.segment<3>(idx::vel);
  y.bg += dx.segment<3>(idx::bg);
  y.ba += dx.segment<3>(idx::ba);
  y.g = so3::exp(tilt(dx.segment<2>(idx::grav))) * g;
  y.R_IL = so3::normalise(R_IL * so3::exp(dx.segment<3>(idx::rotIL)));
  y.p_IL += dx.segment<3>(idx::posIL);
  return y;
}

Eigen::Matrix<double, kStateDim, 1> NavState::minus(const NavState& y) const {
  Eigen::Matrix<double, kStateDim, 1> d;
  d.segment<3>(idx::rot) = so3::log(y.R.transpose() * R);
  d.segment<3>(idx::pos) = p - y.p;
  d.segment<3>(idx::vel) = v - y.v;
  d.segment<3>(idx::bg) = bg - y.bg;
  d.segment<3>(idx::ba) = ba - y.ba;
  d.segment<2>(idx::grav) = gravityTilt(g, y.g);
  d.segment<3>(idx::rotIL) = so3::log(y.R_IL.transpose() * R_IL);
  d.segment<3>(idx::posIL) = p_IL - y.p_IL;
  return d;
}

ImuNoise ImuNoise::fromRig(const RigImu& imu, double scale) {
  return ImuNoise{imu.gyroNoise * scale, imu.accelNoise * scale, imu.gyroBiasWalk * scale, imu.accelBiasWalk * scale};
}

ImuSample interpolate(const ImuSample& a, const ImuSample& b, Nanoseconds t) {
  ImuSample s;
  s.stamp = t;
  const double span = static_cast<double>(b.stamp - a.stamp);
  const double f = span > 0 ? static_cast<double>(t - a.stamp) / span : 0.0;
  s.gyro = a.gyro + f * (b.gyro - a.gyro);
  s.accel = a.accel + f * (b.accel - a.accel);
  return s;
}

StepMotion propagate(NavState& x, StateCovariance* P, const ImuSample& a, const ImuSample& b, const ImuNoise& noise) {
  const double dt = toSeconds(b.stamp - a.stamp);
  const Eigen::Vector3d w = 0.5 * (a.gyro + b.gyro) - x.bg;
  const Eigen::Vector3d am = 0.5 * (a.accel + b.accel) - x.ba;
  const Eigen::Matrix3d R0 = x.R;
  const Eigen::Matrix3d R1 = so3::normalise(R0 * so3::exp(w * dt));
  const Eigen::Vector3d accW = 0.5 * (R0 * (a.accel - x.ba) + R1 * (b.accel - x.ba)) + x.g;
  if (P) {
    const Eigen::Matrix3d Rm = R0 * so3::exp(0.5 * dt * w);
    StateCovariance F = StateCovariance::Identity();
    F.block<3, 3>(idx::rot, idx::rot) = so3::exp(-w * dt);
    F.block<3, 3>(idx::rot, idx::bg) = -so3::rightJacobian(w * dt) * dt;
    F.block<3, 3>(idx::pos, idx::vel) = Eigen::Matrix3d::Identity() * dt;
    F.block<3, 3>(idx::vel, idx::rot) = -Rm * so3::hat(am) * dt;
    F.block<3, 3>(idx::vel, idx::ba) = -Rm * dt;
    F.block<3, 2>(idx::vel, idx::grav) = gravityTangent(x.g) * dt;
    StateCovariance FP = F * (*P);
    *P = FP * F.transpose();
    const auto add = [&](int i, double density) { P->block<3, 3>(i, i).diagonal().array() += density * density * dt; };
    add(idx::rot, noise.gyro);
    add(idx::vel, noise.accel);
    add(idx::bg, noise.gyroBias);
    add(idx::ba, noise.accelBias);
  }
  x.p += x.v * dt + 0.5 * accW * dt * dt;
  x.v += accW * dt;
  x.R = R1;
  x.stamp = b.stamp;
  return StepMotion{accW, w};
}

}  // namespace thermomap::estimator

#include "estimator/lio/imu_propagation.hpp"

#include <cmath>

#include "estimator/lio/so3.hpp"

namespace thermomap::estimator {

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
  y.g += dx.segment<3>(idx::grav);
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
  d.segment<3>(idx::grav) = g - y.g;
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
    F.block<3, 3>(idx::vel, idx::grav) = Eigen::Matrix3d::Identity() * dt;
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

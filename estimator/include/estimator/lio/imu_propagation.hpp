#pragma once
// The filter state x = [p, v, q, b_a, b_g, g] (+ the LiDAR-IMU extrinsic) and its IMU
// propagation: the kinematic model a_W = R (a_m - b_a - n_a) + g, w = w_m - b_g - n_g, integrated
// by the mid-point rule, and the error-state covariance propagated with process noise from the
// IMU noise densities. Error-state order (23): [dtheta, dp, dv, db_g, db_a, dg, dtheta_IL, dp_IL],
// rotation errors on the right (R = R_hat exp(dtheta)). Gravity keeps its magnitude and has two
// degrees of freedom: g = Exp([dg_0, dg_1, 0]) g_hat, tilted about W's horizontal axes (W is
// levelled at the initialisation, so g stays far from the horizontal plane and the two tilts
// span its tangent plane everywhere the filter goes).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/rig.hpp"
#include "core/sensor_data.hpp"
#include "core/time.hpp"

namespace thermomap::estimator {

constexpr int kStateDim = 23;
using StateCovariance = Eigen::Matrix<double, kStateDim, kStateDim>;
namespace idx {
constexpr int rot = 0, pos = 3, vel = 6, bg = 9, ba = 12, grav = 15, rotIL = 17, posIL = 20;
}

struct NavState {
  Nanoseconds stamp = 0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // R_W_I
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // IMU position in W
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      // velocity in W
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();     // gyroscope bias
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();     // accelerometer bias
  Eigen::Vector3d g{0, 0, -9.81};                   // gravity in W
  Eigen::Matrix3d R_IL = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_IL = Eigen::Vector3d::Zero();

  Eigen::Isometry3d pose() const;  // T_W_I
  // x [+] dx and x [-] y on the manifold (23-vectors in the error-state order).
  NavState plus(const Eigen::Matrix<double, kStateDim, 1>& dx) const;
  Eigen::Matrix<double, kStateDim, 1> minus(const NavState& y) const;
};

// dg/d(dg) at dg = 0: how the two gravity tilts move g (3x2, -[g]x [e_x e_y]).
Eigen::Matrix<double, 3, 2> gravityTangent(const Eigen::Vector3d& g);

struct ImuNoise {
  double gyro = 1.7e-4, accel = 2.0e-3;           // white noise densities
  double gyroBias = 2.0e-5, accelBias = 3.0e-3;  // bias random walks
  static ImuNoise fromRig(const RigImu& imu, double scale = 1.0);
};

// One mid-point step from sample a to sample b (the state is at a.stamp). With P, the
// covariance is propagated too. Returns the world acceleration and body rate used (for
// interpolating poses inside the step).
struct StepMotion {
  Eigen::Vector3d accelW, omega;
};
StepMotion propagate(NavState& x, StateCovariance* P, const ImuSample& a, const ImuSample& b, const ImuNoise& noise);

// Linear interpolation of two samples at time t.
ImuSample interpolate(const ImuSample& a, const ImuSample& b, Nanoseconds t);

}  // namespace thermomap::estimator

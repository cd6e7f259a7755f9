#pragma once
// Closed-form pieces shared by the simulated motions: a value with its first two time
// derivatives, sine waves, and the trajectory state of a ZYX Euler pose.
#include <cmath>

#include "drivers/sim/trajectory.hpp"

namespace thermomap::drivers::sim {

constexpr double kDeg = M_PI / 180.0;
constexpr double kTwoPi = 2 * M_PI;

// f(t), f'(t), f''(t).
struct Jet {
  double f = 0, d = 0, dd = 0;
};
inline Jet operator+(Jet a, Jet b) { return {a.f + b.f, a.d + b.d, a.dd + b.dd}; }
inline Jet operator*(Jet a, Jet b) { return {a.f * b.f, a.d * b.f + a.f * b.d, a.dd * b.f + 2 * a.d * b.d + a.f * b.dd}; }

// a*sin(w t + c) with its first two derivatives.
struct Wave {
  double a, w, c;
  double f(double t) const { return a * std::sin(w * t + c); }
  double d(double t) const { return a * w * std::cos(w * t + c); }
  double dd(double t) const { return -a * w * w * std::sin(w * t + c); }
  Jet jet(double t) const { return {f(t), d(t), dd(t)}; }
};

// Position p (with v, a) and attitude R = Rz(yaw) Ry(pitch) Rx(roll) with the Euler rates.
inline TrajectoryState eulerState(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& a, double yaw,
                                  double yawRate, double pitch, double pitchRate, double roll, double rollRate) {
  TrajectoryState s;
  s.T_S_I.translation() = p;
  s.T_S_I.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
  s.velocity = v;
  s.acceleration = a;
  // Body rates of R = Rz(yaw) Ry(pitch) Rx(roll).
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  s.omega = Eigen::Vector3d(rollRate - yawRate * sp, pitchRate * cr + yawRate * cp * sr, -pitchRate * sr + yawRate * cp * cr);
  return s;
}

}  // namespace thermomap::drivers::sim

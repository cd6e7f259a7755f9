#include "drivers/sim/trajectory.hpp"

#include <cmath>

namespace thermomap::drivers::sim {
namespace {

// a*sin(w t + c) with its first two derivatives.
struct Wave {
  double a, w, c;
  double f(double t) const { return a * std::sin(w * t + c); }
  double d(double t) const { return a * w * std::cos(w * t + c); }
  double dd(double t) const { return -a * w * w * std::sin(w * t + c); }
};

constexpr double kDeg = M_PI / 180.0;
constexpr double kTwoPi = 2 * M_PI;

}  // namespace

TrajectoryState WalkTrajectory::walk(double t) const {
  const WalkPlan& P = plan_;
  const double rate = P.speed / std::sqrt(0.5 * (P.semiX * P.semiX + P.semiY * P.semiY));
  const double phi = P.phase + rate * t;
  // Gait: vertical bob at the step frequency, lateral sway at half of it.
  const Wave bob{0.025, kTwoPi * 1.8, 0}, swayX{0.015, kTwoPi * 0.9, 0}, swayY{0.015, kTwoPi * 0.9, 1.9};
  const Eigen::Vector3d p(P.centre.x() + P.semiX * std::cos(phi) + swayX.f(t),
                          P.centre.y() + P.semiY * std::sin(phi) + swayY.f(t), P.height + bob.f(t));
  const Eigen::Vector3d v(-P.semiX * rate * std::sin(phi) + swayX.d(t), P.semiY * rate * std::cos(phi) + swayY.d(t),
                          bob.d(t));
  const Eigen::Vector3d a(-P.semiX * rate * rate * std::cos(phi) + swayX.dd(t),
                          -P.semiY * rate * rate * std::sin(phi) + swayY.dd(t), bob.dd(t));

  // Yaw toward the look-at point, with a slow scanning sway and a faster hand jitter.
  const double dx = P.lookAt.x() - p.x(), dy = P.lookAt.y() - p.y();
  const Wave scan{25 * kDeg, kTwoPi * 0.3, 0}, jitter{4 * kDeg, kTwoPi * 1.5, 0.7};
  const double yaw = std::atan2(dy, dx) + scan.f(t) + jitter.f(t);
  const double yawRate = (-dx * v.y() + dy * v.x()) / (dx * dx + dy * dy) + scan.d(t) + jitter.d(t);
  const Wave pitchWave{3 * kDeg, kTwoPi * 1.8, 0.4}, rollWave{3 * kDeg, kTwoPi * 0.9, 1.1};
  const double pitch = -5 * kDeg + pitchWave.f(t), pitchRate = pitchWave.d(t);
  const double roll = rollWave.f(t), rollRate = rollWave.d(t);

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

TrajectoryState WalkTrajectory::at(double t) const {
  // Time warp: tau = 0 while static; on the ramp tau' = s(u) = 10u^3 - 15u^4 + 6u^5 (u in [0, 1]),
  // whose first two derivatives vanish at both ends; afterwards tau' = 1.
  if (staticStart_ <= 0 && ramp_ <= 0) return walk(t);
  double tau = t, rate = 1, rateDot = 0;
  if (t <= staticStart_) {
    tau = 0, rate = 0;
  } else if (t < staticStart_ + ramp_) {
    const double u = (t - staticStart_) / ramp_;
    tau = ramp_ * u * u * u * u * (2.5 - 3 * u + u * u);
    rate = u * u * u * (10 - 15 * u + 6 * u * u);
    rateDot = 30 * u * u * (1 - u) * (1 - u) / ramp_;
  } else {
    tau = t - staticStart_ - 0.5 * ramp_;
  }
  TrajectoryState s = walk(tau);
  s.acceleration = s.acceleration * (rate * rate) + s.velocity * rateDot;
  s.velocity *= rate;
  s.omega *= rate;
  return s;
}

}  // namespace thermomap::drivers::sim

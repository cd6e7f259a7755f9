#include "drivers/sim/trajectory.hpp"

#include <cmath>

#include "core/error.hpp"
#include "drivers/sim/route_trajectory.hpp"
#include "motion_math.hpp"

namespace thermomap::drivers::sim {

TrajectoryState WalkTrajectory::at(double t) const {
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

  return eulerState(p, v, a, yaw, yawRate, pitch, pitchRate, roll, rollRate);
}

TrajectoryState StartWarp::at(double t) const {
  // Time warp: tau = 0 while static; on the ramp tau' = s(u) = 10u^3 - 15u^4 + 6u^5 (u in [0, 1]),
  // whose first two derivatives vanish at both ends; afterwards tau' = 1.
  if (staticStart_ <= 0 && ramp_ <= 0) return motion_->at(t);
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
  TrajectoryState s = motion_->at(tau);
  s.acceleration = s.acceleration * (rate * rate) + s.velocity * rateDot;
  s.velocity *= rate;
  s.omega *= rate;
  return s;
}

const char* motionName(Motion motion) { return motion == Motion::Handheld ? "handheld" : "walk"; }

Motion parseMotion(const std::string& text, const std::string& option) {
  if (text == "walk") return Motion::Walk;
  if (text == "handheld") return Motion::Handheld;
  throw InputError(option + ": unknown motion '" + text + "' (expected walk or handheld)");
}

std::unique_ptr<const Trajectory> makeTrajectory(const WalkPlan& plan, Motion motion, double staticStart, double ramp) {
  std::unique_ptr<const Trajectory> m;
  if (motion == Motion::Walk) m = std::make_unique<WalkTrajectory>(plan);
  else m = std::make_unique<RouteTrajectory>(plan.route.empty() ? handheldRoute(plan) : plan.route);
  if (staticStart <= 0) return m;
  return std::make_unique<StartWarp>(std::move(m), staticStart, ramp);
}

}  // namespace thermomap::drivers::sim

// The handheld loop a scene without a route of its own gets: its walking ellipse, walked the
// way operators carry a scanner (see handheldRoute in route_trajectory.hpp).
#include <algorithm>
#include <cmath>

#include "drivers/sim/route_trajectory.hpp"

namespace thermomap::drivers::sim {
namespace {

constexpr double kPi = M_PI;
constexpr double kBasePitch = 5;     // deg up, as the walk's
constexpr double kGlance = 45;       // deg, reached in kGlanceTime
constexpr double kGlanceTime = 0.5;  // s: a peak rate of 1.875 * 45 / 0.5 = 169 deg/s
constexpr double kTurn = 90;         // deg, turned in place in kTurnTime
constexpr double kTurnTime = 1.0;    // s: 169 deg/s at the peak; the hand shake adds ~15
constexpr double kTilt = 35;         // deg up, reached in 1 s
constexpr double kEase = 1.6;        // s to stop from walking pace (or start), at half pace
constexpr double kClosingStop = 3.5;  // s at least: longer than the default static start's delay

double wrapDeg(double a) { return a - 360 * std::round(a / 360); }

class LoopBuilder {
 public:
  LoopBuilder(const WalkPlan& plan, double pace)
      : P_(plan),
        rate_(pace * plan.speed / std::sqrt(0.5 * (plan.semiX * plan.semiX + plan.semiY * plan.semiY))),
        phi_(plan.phase) {
    pathYaw_ = lookYaw(position(phi_));
    route_.push_back({0, position(phi_), pathYaw_, kBasePitch, 0});
  }

  double phase() const { return phi_; }

  // Walks `dt` seconds along the ellipse at `pace` (1: the plan's speed).
  void advance(double dt, double pace = 1, double yawOffset = 0) {
    phi_ += rate_ * dt * pace;
    t_ += dt;
    const Eigen::Vector3d p = position(phi_);
    pathYaw_ += wrapDeg(lookYaw(p) - pathYaw_);
    route_.push_back({t_, p, pathYaw_ + yawOffset, kBasePitch, 0});
  }
  // Walks on to phase `phi` with waypoints about a second apart.
  void walkTo(double phi) {
    if (phi <= phi_) return;
    const int n = std::max(1, static_cast<int>(std::lround((phi - phi_) / rate_)));
    const double dt = (phi - phi_) / rate_ / n;
    for (int i = 0; i < n; ++i) advance(dt);
  }
  // Walks on to phase `phi`, slowing down, and stands there for `hold` seconds.
  void stopAt(double phi, double hold) {
    walkTo(phi - rate_ * 0.5 * kEase);
    advance(kEase, 0.5);
    route_.back().hold = hold;
    t_ += hold;
  }
  void resume() { advance(kEase, 0.5); }
  // A quick look aside while walking: turn, hold for a moment, turn back.
  void glance(double sign) {
    advance(kGlanceTime, 1, sign * kGlance);
    advance(0.4, 1, sign * kGlance);
    advance(kGlanceTime);
  }
  // Standing: the rig turns to `yawOffset` (deg) and `pitch` (deg up) in `time`, holds, turns back.
  void look(double yawOffset, double pitch, double time, double hold) {
    const RouteWaypoint here = route_.back();
    t_ += time;
    route_.push_back({t_, here.position, here.yawDeg + yawOffset, pitch, hold});
    t_ += hold + time;
    route_.push_back({t_, here.position, here.yawDeg, here.pitchDeg, 0.3});
    t_ += 0.3;
  }
  // Turning in place toward the look-at point's side of the loop: from the ellipse's centre
  // toward it is where a scene keeps its structure.
  double turnSign() const {
    const Eigen::Vector2d toward = (P_.lookAt.head<2>() - P_.centre).normalized();
    const double left = (route_.back().yawDeg + kTurn) * kPi / 180, right = (route_.back().yawDeg - kTurn) * kPi / 180;
    return Eigen::Vector2d(std::cos(left), std::sin(left)).dot(toward) >= Eigen::Vector2d(std::cos(right), std::sin(right)).dot(toward)
               ? 1
               : -1;
  }
  // Back at the start, standing there for kClosingStop.
  std::vector<RouteWaypoint> close() {
    const RouteWaypoint& first = route_.front();
    walkTo(P_.phase + 2 * kPi - rate_ * 0.5 * kEase);
    advance(kEase, 0.5);
    RouteWaypoint& last = route_.back();
    last.position = first.position;
    last.yawDeg = first.yawDeg + 360 * std::round((last.yawDeg - first.yawDeg) / 360);
    last.hold = kClosingStop;
    return route_;
  }

 private:
  Eigen::Vector3d position(double phi) const {
    return {P_.centre.x() + P_.semiX * std::cos(phi), P_.centre.y() + P_.semiY * std::sin(phi), P_.height};
  }
  double lookYaw(const Eigen::Vector3d& p) const {
    return std::atan2(P_.lookAt.y() - p.y(), P_.lookAt.x() - p.x()) * 180 / kPi;
  }

  const WalkPlan& P_;
  double rate_, phi_, t_ = 0, pathYaw_ = 0;
  std::vector<RouteWaypoint> route_;
};

// One lap at `pace` times the plan's speed, ending with the shortest closing stop.
std::vector<RouteWaypoint> lap(const WalkPlan& plan, double pace) {
  LoopBuilder b(plan, pace);
  const double loop = 2 * kPi, phi0 = plan.phase;
  b.resume();
  b.walkTo(phi0 + 0.10 * loop);
  b.glance(-1);
  b.stopAt(phi0 + 0.25 * loop, 0.5);
  b.look(b.turnSign() * kTurn, kBasePitch, kTurnTime, 1.5);
  b.resume();
  b.stopAt(phi0 + 0.38 * loop, 0.5);
  b.look(0, kTilt, 1.0, 2.0);
  b.resume();
  b.walkTo(phi0 + 0.55 * loop);
  b.glance(1);
  b.stopAt(phi0 + 0.75 * loop, 0.5);
  b.look(b.turnSign() * kTurn, kBasePitch, kTurnTime, 1.5);
  b.resume();
  b.walkTo(phi0 + 0.88 * loop);
  b.glance(-1);
  return b.close();
}

double period(const std::vector<RouteWaypoint>& route) { return route.back().time + route.back().hold; }

}  // namespace

// The lap's period made a multiple of 30 s: by a pace within 15 % of the plan's speed (found by
// bisection: the period falls as the pace rises), else by a longer closing stop.
std::vector<RouteWaypoint> handheldRoute(const WalkPlan& plan) {
  constexpr double kSlowest = 0.85, kFastest = 1.15;
  const double target = std::max(30.0, 30 * std::round(period(lap(plan, 1)) / 30));
  double lo = kSlowest, hi = kFastest;
  std::vector<RouteWaypoint> route;
  if (period(lap(plan, lo)) >= target && period(lap(plan, hi)) <= target) {
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      (period(lap(plan, mid)) > target ? lo : hi) = mid;
    }
    route = lap(plan, hi);
  } else {
    route = lap(plan, 1);
  }
  RouteWaypoint& last = route.back();  // its hold is kClosingStop: made up to the multiple of 30 s
  last.hold = 30 * std::ceil((last.time + last.hold) / 30 - 1e-9) - last.time;
  return route;
}

}  // namespace thermomap::drivers::sim

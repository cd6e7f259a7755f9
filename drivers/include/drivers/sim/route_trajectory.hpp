#pragma once
// The handheld motion: a route (route.hpp) interpolated by quintic Hermite pieces per channel
// (x, y, z, yaw, pitch, gait), C2 everywhere including the wrap of the loop, with the gait's bob
// and sway faded in while walking and out at stops, and hand shake (a slow wander and a tremor)
// throughout. Every overlay frequency fits a whole number of cycles in the route's period, so
// the motion repeats exactly: pose and derivatives at t + period equal those at t (the yaw
// gains the loop's whole turns).
#include <array>
#include <vector>

#include "drivers/sim/route.hpp"
#include "drivers/sim/trajectory.hpp"

namespace thermomap::drivers::sim {

class RouteTrajectory final : public Trajectory {
 public:
  explicit RouteTrajectory(const std::vector<RouteWaypoint>& route);  // validates it (InputError)
  TrajectoryState at(double t) const override;  // from the first waypoint at t = 0, repeating
  double period() const { return period_; }

  static constexpr int kChannels = 6;  // x, y, z, yaw, pitch, gait

 private:
  struct Segment {
    double t0 = 0, h = 1;
    std::array<std::array<double, 6>, kChannels> c{};  // polynomial in s = (t - t0) / h
  };
  std::vector<Segment> segments_;
  double period_ = 0, turnPerLap_ = 0;  // yaw gained per lap, rad (whole turns)
};

// A handheld loop derived from the plan's ellipse: the same loop walked with glances (yaw bursts
// up to about 180 deg/s with the hand shake), stops with turns in place, a stop tilted up at
// 35 deg, and a closing stop at the start. Its period is a multiple of 30 s (the pace within
// 15 % of the plan's speed, else a longer closing stop), and the closing stop outlasts the
// default static start's delay (2.75 s), so a sequence of whole laps ends at rest where it
// started.
std::vector<RouteWaypoint> handheldRoute(const WalkPlan& plan);

}  // namespace thermomap::drivers::sim

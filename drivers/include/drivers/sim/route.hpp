#pragma once
// A handheld route: the waypoints an operator's rig passes, as a scene supplies them. The
// simulator interpolates them with C2 quintic pieces (route_trajectory.hpp) and adds gait bob
// and hand shake, so waypoints carry only the intent: where, when, facing what.
//
// A route is a loop: the first waypoint is at time 0, the last one returns to the first's pose
// (position and pitch equal, yaw equal up to whole turns), and the period is the last
// waypoint's time plus its hold. Longer sequences repeat the loop.
//
// Rules of the interpolation that a route's author relies on:
// - A stop: a waypoint with `hold` > 0 (the rig stands still, facing the same way, for that long)
//   or two successive waypoints at the same position. The rig comes to rest there: velocity and
//   acceleration vanish, the gait stops.
// - A turn in place: successive waypoints at the same position with different yaw; the yaw
//   eases in and out (quintic smoothstep), so its peak rate is 1.875 * turn / duration.
// - Yaw and pitch never overshoot between waypoints (monotone between them); a waypoint whose
//   yaw or pitch is a turning point or equals a neighbour's is passed at zero rate there.
// - A stair: waypoints at its foot and head with the heights apart, e.g. 3 m over 6 s (17-18
//   steps of 0.17 m); the gait bob adds the steps' rise and fall.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace thermomap::drivers::sim {

struct RouteWaypoint {
  double time = 0;                                    // s from the route's start, increasing
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // IMU position in the scene frame, m
  double yawDeg = 0;    // heading of the rig's forward (x) axis, from +x toward +y; not wrapped:
                        // 350 then 370 turns 20 deg left, 350 then 10 turns 340 deg right
  double pitchDeg = 0;  // forward axis above the horizon (positive: looking up), in (-90, 90)
  double hold = 0;      // s standing still here before moving on
};

// Where a route breaks the rules: `where` is "" (the route as a whole) or "[i].key" (t,
// position, yaw_deg, pitch_deg, hold), `why` the rule.
struct RouteProblem {
  std::string where, why;
};
// The first problem: fewer than 3 waypoints, a non-finite value, pitch outside (-90, 90), a
// negative hold, a first t other than 0, a t less than 0.05 s after the previous one's t plus
// its hold, or a last waypoint off the first's pose (1 mm, 0.01 deg).
std::optional<RouteProblem> findRouteProblem(const std::vector<RouteWaypoint>& route);
// Throws InputError "field[i].key: why" for the first problem.
void validateRoute(const std::vector<RouteWaypoint>& route, const std::string& field);

}  // namespace thermomap::drivers::sim

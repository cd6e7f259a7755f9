#include "drivers/sim/route.hpp"

#include <cmath>

#include "core/error.hpp"

namespace thermomap::drivers::sim {
namespace {

// Closer waypoints would ask for accelerations no rig is carried with.
constexpr double kMinGap = 0.05;         // s
constexpr double kClosePosition = 1e-3;  // m
constexpr double kCloseAngle = 0.01;     // deg

RouteProblem at(std::size_t i, const char* key, const std::string& why) {
  std::string where = std::to_string(i);  // appended, not "[" + ...: GCC 12 warns (-Wrestrict) on that
  where.insert(where.begin(), '[');
  where.append("].").append(key);
  return {where, why};
}

std::optional<RouteProblem> waypointProblem(const std::vector<RouteWaypoint>& route, std::size_t i) {
  const RouteWaypoint& w = route[i];
  if (!std::isfinite(w.time)) return at(i, "t", "must be a finite number");
  if (!w.position.allFinite()) return at(i, "position", "must be finite numbers");
  if (!std::isfinite(w.yawDeg)) return at(i, "yaw_deg", "must be a finite number");
  if (!(std::abs(w.pitchDeg) < 90)) return at(i, "pitch_deg", "must be in (-90, 90)");
  if (!(w.hold >= 0 && std::isfinite(w.hold))) return at(i, "hold", "must be 0 or more seconds");
  if (i == 0 && w.time != 0) return at(i, "t", "the first waypoint must be at t = 0");
  if (i > 0 && !(w.time >= route[i - 1].time + route[i - 1].hold + kMinGap))
    return at(i, "t", "must be at least 0.05 s after the previous waypoint's t plus its hold");
  return std::nullopt;
}

}  // namespace

std::optional<RouteProblem> findRouteProblem(const std::vector<RouteWaypoint>& route) {
  if (route.size() < 3)
    return RouteProblem{"", "a route needs at least 3 waypoints (a loop back to the first), got " + std::to_string(route.size())};
  for (std::size_t i = 0; i < route.size(); ++i)
    if (auto problem = waypointProblem(route, i)) return problem;
  const RouteWaypoint &first = route.front(), &last = route.back();
  const std::size_t n = route.size() - 1;
  if ((last.position - first.position).norm() > kClosePosition)
    return at(n, "position", "a route is a loop: the last waypoint must return to the first's position");
  if (std::abs(last.pitchDeg - first.pitchDeg) > kCloseAngle)
    return at(n, "pitch_deg", "a route is a loop: the last waypoint must have the first's pitch");
  const double turns = (last.yawDeg - first.yawDeg) / 360;
  if (std::abs(turns - std::round(turns)) * 360 > kCloseAngle)
    return at(n, "yaw_deg", "a route is a loop: the last waypoint's yaw must be the first's up to whole turns");
  return std::nullopt;
}

void validateRoute(const std::vector<RouteWaypoint>& route, const std::string& field) {
  if (const auto problem = findRouteProblem(route)) throw InputError(field + problem->where + ": " + problem->why);
}

}  // namespace thermomap::drivers::sim

#include "sim/walk_visibility.hpp"

#include <cmath>

#include "drivers/sim/trajectory.hpp"

namespace thermomap::drivers::sim {

int walkSightings(const Scene& scene, const WalkPlan& plan, const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                  double tEnd, double step, const Sighting& limits) {
  constexpr double kDeg = M_PI / 180;
  const WalkTrajectory walk(plan);
  int seen = 0;
  for (double t = 0; t <= tEnd + 1e-9; t += step) {
    const Eigen::Vector3d eye = walk.at(t).T_S_I.translation();
    const Eigen::Vector3d d = point - eye;
    const double range = d.norm();
    if (range > limits.maxRange || range < 0.3) continue;
    const Eigen::Vector3d dir = d / range;
    if (-dir.dot(normal) < std::cos(limits.maxIncidence * kDeg)) continue;
    const double look = std::atan2(plan.lookAt.y() - eye.y(), plan.lookAt.x() - eye.x());
    double bearing = std::atan2(dir.y(), dir.x()) - look;
    bearing = std::remainder(bearing, 2 * M_PI);
    if (std::abs(bearing) > limits.maxBearing * kDeg) continue;
    const double elevation = std::asin(dir.z());
    if (elevation < limits.minElevation * kDeg || elevation > limits.maxElevation * kDeg) continue;
    const Hit hit = scene.intersect(eye, dir, range + 0.05);
    if (hit.valid() && hit.t < range - 0.03) continue;
    ++seen;
  }
  return seen;
}

}  // namespace thermomap::drivers::sim

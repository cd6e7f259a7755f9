#include "host/gravity_error.hpp"

#include <algorithm>
#include <cmath>

namespace thermomap::host {

std::optional<GravityError> gravityError(const Trajectory& estimate, const Trajectory& truth, double skipSeconds) {
  if (truth.empty()) return std::nullopt;
  const Nanoseconds from = truth.poses().front().stamp + fromSeconds(skipSeconds);
  GravityError e;
  double sum = 0;
  for (const StampedPose& p : estimate.poses()) {
    if (p.stamp < from) continue;
    const std::optional<Eigen::Isometry3d> t = truth.at(p.stamp);
    if (!t) continue;
    const Eigen::Vector3d upEst = p.T.linear().transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d upTrue = t->linear().transpose() * Eigen::Vector3d::UnitZ();
    // atan2 of sine and cosine: accurate at the hundredths of a degree measured here.
    const double deg = std::atan2(upEst.cross(upTrue).norm(), upEst.dot(upTrue)) * 180.0 / M_PI;
    sum += deg;
    e.maxDeg = std::max(e.maxDeg, deg);
    ++e.poses;
  }
  if (e.poses == 0) return std::nullopt;
  e.meanDeg = sum / double(e.poses);
  return e;
}

}  // namespace thermomap::host

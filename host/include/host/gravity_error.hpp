#pragma once
// How far a trajectory's world frame is from level: for each estimate pose, the angle between
// world up seen from the body in the estimate and in the truth (R_est^T z vs R_true^T z). It needs
// no alignment and ignores either world's yaw; a map tilted by a degree shows it at every pose.
#include <optional>

#include "core/trajectory.hpp"

namespace thermomap::host {

struct GravityError {
  double meanDeg = 0, maxDeg = 0;
  std::size_t poses = 0;
};

// Over the estimate poses inside the truth's span that come at least skipSeconds after the
// truth's first pose (the filter's time to converge); nullopt when there are none.
std::optional<GravityError> gravityError(const Trajectory& estimate, const Trajectory& truth, double skipSeconds = 20);

}  // namespace thermomap::host

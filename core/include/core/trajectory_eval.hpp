#pragma once
// Trajectory accuracy against ground truth: the truth interpolated at every estimate stamp, an
// SE(3) alignment (Umeyama, no scale), the absolute trajectory error (ATE) and the relative
// drift: the end-point error of the motion from the first matched pose, in % of path length.
#include <Eigen/Geometry>
#include <vector>

#include "core/trajectory.hpp"

namespace thermomap {

struct TrajectoryEvaluation {
  int matched = 0;           // estimate poses inside the truth's span
  double ateRmse = 0;        // m, after alignment
  double ateMax = 0;         // m
  double rotationRmseDeg = 0;  // deg, after alignment
  double driftPercent = 0;   // |end-point error relative to the first pose| / path length * 100
  double pathLength = 0;     // m, truth over the matched span
  Eigen::Isometry3d T_truth_estimate = Eigen::Isometry3d::Identity();  // the alignment
  double planarSpread = 0;   // m, the truth positions' second principal standard deviation: a
                             // path along a line (or a rig at rest) leaves the rotation unfixed
};

// T minimising sum |to_i - T from_i|^2 over rotations and translations.
Eigen::Isometry3d alignSE3(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to);

// Throws InputError when fewer than 3 estimate poses fall inside the truth's time span.
TrajectoryEvaluation evaluateTrajectory(const Trajectory& estimate, const Trajectory& truth);

}  // namespace thermomap

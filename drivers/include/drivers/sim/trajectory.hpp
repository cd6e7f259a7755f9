#pragma once
// Hand-held walking in closed form, so the IMU reads exact derivatives: an ellipse at a
// constant angular rate with step bob and sway, the rig yawing toward a look-at point with a
// scanning sway, small pitch/roll from the gait. Poses are T_S_I (IMU in the scene frame).
// An optional static start: the rig rests for `staticStart` seconds, then eases into the walk
// through a smooth time warp (walk time tau(t) with tau' rising 0 -> 1 by a quintic smoothstep
// over `ramp` seconds), so velocity, acceleration and body rates stay continuous.
#include <Eigen/Geometry>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

struct TrajectoryState {
  Eigen::Isometry3d T_S_I = Eigen::Isometry3d::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // scene frame, m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // scene frame, m/s^2
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();         // body rate in the IMU frame, rad/s
};

class WalkTrajectory {
 public:
  explicit WalkTrajectory(const WalkPlan& plan, double staticStart = 0, double ramp = 0)
      : plan_(plan), staticStart_(staticStart), ramp_(ramp) {}
  TrajectoryState at(double t) const;  // t in seconds from the sequence start

 private:
  TrajectoryState walk(double tau) const;  // the walk itself, moving from tau = 0
  WalkPlan plan_;
  double staticStart_ = 0, ramp_ = 0;
};

}  // namespace thermomap::drivers::sim

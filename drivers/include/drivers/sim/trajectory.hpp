#pragma once
// The rig's motion in closed form, so the IMU reads exact derivatives. Poses are T_S_I (IMU in
// the scene frame). Two motions:
// - walk: an ellipse at a constant angular rate with step bob and sway, the rig yawing toward a
//   look-at point with a scanning sway, small pitch/roll from the gait (WalkTrajectory);
// - handheld: a route of waypoints with stops, turns in place, fast yaw bursts and tilts, gait
//   bob and hand shake (RouteTrajectory, route_trajectory.hpp).
// Either may start at rest: StartWarp holds it for `staticStart` seconds, then eases into it
// through a smooth time warp (motion time tau(t) with tau' rising 0 -> 1 by a quintic smoothstep
// over `ramp` seconds), so velocity, acceleration and body rates stay continuous.
#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

struct TrajectoryState {
  Eigen::Isometry3d T_S_I = Eigen::Isometry3d::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // scene frame, m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // scene frame, m/s^2
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();         // body rate in the IMU frame, rad/s
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual TrajectoryState at(double t) const = 0;  // t in seconds from the sequence start
};

enum class Motion { Walk, Handheld };
const char* motionName(Motion motion);  // "walk", "handheld"
// "walk" or "handheld"; throws InputError naming `option` otherwise.
Motion parseMotion(const std::string& text, const std::string& option = "--motion");

class WalkTrajectory final : public Trajectory {
 public:
  explicit WalkTrajectory(const WalkPlan& plan) : plan_(plan) {}
  TrajectoryState at(double t) const override;  // moving from t = 0

 private:
  WalkPlan plan_;
};

class StartWarp final : public Trajectory {
 public:
  StartWarp(std::unique_ptr<const Trajectory> motion, double staticStart, double ramp)
      : motion_(std::move(motion)), staticStart_(staticStart), ramp_(ramp) {}
  TrajectoryState at(double t) const override;

 private:
  std::unique_ptr<const Trajectory> motion_;
  double staticStart_ = 0, ramp_ = 0;
};

// The scene's motion of this kind (handheld: the plan's route, or one derived from its
// ellipse), behind a StartWarp when staticStart > 0.
std::unique_ptr<const Trajectory> makeTrajectory(const WalkPlan& plan, Motion motion, double staticStart, double ramp);

}  // namespace thermomap::drivers::sim

#pragma once
// Whether the walk (WalkTrajectory) brings a surface point into the cameras' view: a check for
// the scenes that plant anomalies, and for their tests.
#include <Eigen/Core>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

struct Sighting {
  double maxRange = 15;      // m from the rig
  double maxIncidence = 65;  // deg between the surface normal and the line of sight
  // The view cone, narrower than the thermal camera's 59 x 49 deg so the walk's sway does not
  // carry it out of the image: bearing from the look-at direction, elevation of the line of sight.
  double maxBearing = 26, minElevation = -17, maxElevation = 24;  // deg
};

// The number of walk times t = 0, step, ... <= tEnd (motion time, from the start of the
// ellipse) at which `point` (on a surface whose outward normal is `normal`) is in view, within
// range, faced and not hidden behind anything nearer than itself.
int walkSightings(const Scene& scene, const WalkPlan& plan, const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                  double tEnd, double step, const Sighting& limits = {});

}  // namespace thermomap::drivers::sim

#pragma once
// Planting anomalies into a scene under construction (built-in scenes and scene YAML alike):
// each adds its geometry or texture decal and its truth record.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

// A hot box (electrical box, pipe) of `delta` K above its surroundings.
void hotBox(SceneSetup& setup, int id, const std::string& label, Eigen::Vector3d lo, Eigen::Vector3d hi, int material,
            double delta);
// A damp disc on a wall plane whose outward normal is `normal` (an axis direction).
void dampZone(SceneSetup& setup, int id, Eigen::Vector3d centre, Eigen::Vector3d normal, double radius, double delta);
// A crack along a polyline on a wall plane: thin and dark in RGB, a cooler band in the field.
void crack(SceneSetup& setup, int id, const std::vector<Eigen::Vector3d>& polyline, Eigen::Vector3d normal, double delta);

}  // namespace thermomap::drivers::sim

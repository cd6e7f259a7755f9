#pragma once
// Planting anomalies into a scene under construction (built-in scenes and scene YAML alike):
// each adds its geometry or texture decal and its truth record.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "drivers/sim/scenes.hpp"

namespace thermomap::drivers::sim {

// Axes of a surface region facing `normal`: a horizontal tangent, the second tangent, the normal.
Eigen::Matrix3d surfaceAxes(const Eigen::Vector3d& normal);
// A hot box (electrical box, pipe) of `delta` K above its surroundings.
void hotBox(SceneSetup& setup, int id, const std::string& label, Eigen::Vector3d lo, Eigen::Vector3d hi, int material,
            double delta);
// A damp disc on a surface whose outward normal is `normal` (unit).
void dampZone(SceneSetup& setup, int id, Eigen::Vector3d centre, Eigen::Vector3d normal, double radius, double delta,
              double depth = 0.03);
// A warm disc on a surface (a hot bearing, a steam trap): `delta` K at the centre, fading out.
void hotSpot(SceneSetup& setup, int id, const std::string& label, Eigen::Vector3d centre, Eigen::Vector3d normal,
             double radius, double delta, double depth = 0.03);
// A stretch a-b of a pipe of `radius` whose insulation is missing: `delta` K all round.
void hotPipe(SceneSetup& setup, int id, const std::string& label, Eigen::Vector3d a, Eigen::Vector3d b, double radius,
             double delta);
// A crack along a polyline on a surface: thin and dark in RGB, a cooler band in the field.
void crack(SceneSetup& setup, int id, const std::vector<Eigen::Vector3d>& polyline, Eigen::Vector3d normal, double delta,
           double depth = 0.03);

}  // namespace thermomap::drivers::sim

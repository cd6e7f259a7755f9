#pragma once
// The simulated scene's emissivity zones (core/emissivity_zones.hpp) in the world frame W: one
// zone per primitive with its material's emissivity, the smallest first so that a pipe's zone
// wins over the rack beam or the ground it touches, and the scene's reflected apparent
// temperature for all of them. Recorded beside the truth as emissivity_zones.yaml.
#include "core/emissivity_zones.hpp"
#include "drivers/sim/simulator.hpp"

namespace thermomap::drivers::sim {

// Boxes as turned boxes, cylinders as cylinders, planes, prisms and meshes as the turned box
// of least volume around them; each grown by `margin` (m) on every side, so that the voxels on
// a surface (whose centroids scatter by the range noise) fall inside.
EmissivityZones sceneEmissivityZones(const Simulator& sim, double margin = 0.03);

}  // namespace thermomap::drivers::sim

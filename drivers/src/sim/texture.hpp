#pragma once
// Procedural albedo textures: structure for the RGB images to colour with and edges to
// calibrate on (formwork joints, paving joints, noise at two scales). Deterministic functions of
// the surface point, so the PLY vertex colours and the camera pixels agree.
#include <Eigen/Core>

#include "drivers/sim/scene.hpp"

namespace thermomap::drivers::sim {

// p: the surface point in the scene frame; axis: the face's normal axis (picks the 2D plane).
Eigen::Vector3d textureAlbedo(const Material& material, const Eigen::Vector3d& p, int axis);

// Smooth value noise in [0, 1] (deterministic hash lattice, bilinear).
double valueNoise(double x, double y, unsigned salt);

}  // namespace thermomap::drivers::sim

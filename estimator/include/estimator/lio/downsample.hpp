#pragma once
// Voxel-grid downsampling: one point per occupied cell, the point nearest to the cell centre.
#include <Eigen/Core>
#include <vector>

namespace thermomap::estimator {

// Indices into `points` of the kept points, cells in the order they were first seen.
std::vector<int> voxelDownsample(const std::vector<Eigen::Vector3d>& points, double leaf);

}  // namespace thermomap::estimator

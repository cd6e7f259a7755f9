#pragma once
// Thin cold lines: facade cracks. A crack is too narrow and too faint for the cold-region rule
// (a band about one voxel wide, a few tenths of a kelvin below the wall), and a wall is full of
// edges that are as faint. What sets a crack apart is its profile: across it, the voxel is cooler
// and darker than the surface on BOTH sides, where a sun-shade edge, a window frame or a
// material boundary is a step (one side like the voxel) and a shadow is wider than the window.
#include <vector>

#include "host/map_point.hpp"
#include "host/pipeline_config.hpp"
#include "host/surface.hpp"

namespace thermomap::host {

// Per point: whether it lies on a cold line. Tested are the observed points with RGB (the
// darkness across the line is half the test) on a flat surface, not `taken` (hot or cold
// already), at least lineBelowK below their surroundings' median `surrounding` (NaN: unknown).
std::vector<char> coldLineVoxels(const std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces,
                                 double voxelSize, const AnomalyConfig& config, const std::vector<double>& surrounding,
                                 const std::vector<char>& taken);

// Whether a cluster of cold-line voxels is long enough to be a line (its extent along its main axis).
bool isLine(const std::vector<MapPoint>& points, const std::vector<std::size_t>& members, const AnomalyConfig& config);

}  // namespace thermomap::host

#pragma once
// Mixed LiDAR returns (a footprint straddling a depth edge reports a range between the two
// surfaces) and other strays land in voxels of free space. A surface voxel has occupied
// neighbours; a stray has few points and none around it (radius outlier removal as CloudCompare
// and PCL do it, on the voxel grid).
#include <cstddef>
#include <vector>

#include "host/map_point.hpp"

namespace thermomap::host {

// Off by default: beyond 30 m a handheld LiDAR's ground and far walls are sparse voxels with few
// neighbours too (a fifth of the `hall` map), and they are real.
struct IsolatedVoxelFilter {
  std::uint32_t maxPoints = 0;  // map.isolated_max_points: voxels with more LiDAR points always stay; 0: off
  int minNeighbours = 2;        // map.isolated_min_neighbours: occupied voxels among the 26 around
};

// Removes the isolated voxels in place (order of the rest kept); returns how many went.
std::size_t removeIsolatedVoxels(std::vector<MapPoint>& points, double voxelSize, const IsolatedVoxelFilter& filter);

}  // namespace thermomap::host

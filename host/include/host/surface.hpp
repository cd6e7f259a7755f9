#pragma once
// The local surface around each voxel of a map: a plane fitted by weighted PCA (weights: LiDAR
// points per voxel) to the centroids of the voxels within `radius` voxels. The semantic layer
// compares a voxel with the rest of its own surface (same plane), and the export moves noisy
// centroids onto the plane (a one-point voxel carries the full range noise; the plane through
// its neighbours carries a fraction of it).
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "host/map_point.hpp"

namespace thermomap::host {

struct LocalSurface {
  glm::vec3 normal{0.0f};  // unit; zero where the neighbourhood is too small for a plane
  float offset = 0;        // signed distance of the voxel's centroid from the plane, m
  float curvature = 1;     // smallest eigenvalue over their sum: 0 flat, 1/3 isotropic
  std::uint32_t support = 0;  // LiDAR points in the neighbourhood
  float coherence = 0;     // smallest |cos| between this normal and a neighbour's: low at edges
  float rim = 0;           // the neighbourhood's mean off the centroid along the plane, in voxels: ~0.5 on a surface's rim
  bool nearRim = false;    // this voxel or a neighbour lies on a rim (where thermal pixels mix with the background)
  bool planar(float maxCurvature, float minCoherence) const {
    return support > 0 && curvature <= maxCurvature && coherence >= minCoherence;
  }
};

// One per point, in order. The points must be voxel centroids of a map with this voxel size.
// With `only`, surfaces are fitted for the points it flags (the others keep support 0).
std::vector<LocalSurface> localSurfaces(const std::vector<MapPoint>& points, double voxelSize, int radius = 1,
                                        const std::vector<char>* only = nullptr);

struct CentroidRefinement {
  float maxCurvature = 0.05f;  // only flat neighbourhoods (not corners, foliage)...
  float minCoherence = 0.94f;  // ...whose neighbours agree on the normal within 20 deg (not edges)
  int minSupportFactor = 3;    // the neighbourhood holds at least this many times the voxel's points
  int wideRadius = 3;          // voxels whose neighbourhood is too thin (far, sparse surfaces) try this radius
};

// Moves each centroid onto its local plane where the refinement applies, from `surfaces` (radius
// 1) or, where their support is too thin, from a fit over settings.wideRadius; returns how many moved.
std::size_t refineCentroids(std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces, double voxelSize,
                            const CentroidRefinement& settings = {});

}  // namespace thermomap::host

#pragma once
// Comparing voxel maps of the same place from sessions at different times (`thermomap compare`).
// Every session's world frame is its first IMU pose, so for the same walk the maps start aligned
// up to the odometry's drift; point-to-plane ICP of the voxel centroids refines each map onto the
// reference (the first session). Temperature change is read per voxel against the nearest voxel of
// the earlier session.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "host/map_point.hpp"
#include "host/snapshot.hpp"

namespace thermomap::host {

struct SessionMap {
  std::string name;  // the folder's name
  std::filesystem::path dir;
  std::vector<MapPoint> points;
  double trajectoryLength = 0;  // metres, 0 without trajectory.tum
};

// DIR/map.ply (required) and DIR/trajectory.tum (optional). InputError naming the folder.
SessionMap readSession(const std::filesystem::path& dir);

struct AlignOptions {
  double voxelSize = 0.05;
  double maxDistance = 0.3;    // correspondence distance of the first iteration, metres
  double finalDistance = 0.1;  // annealed down to this; overlap and residual are measured here
  int iterations = 30;
  double minOverlap = 0.3;     // share of the moving map's voxels with a partner; below: InputError
  int normalNeighbours = 12;
};

struct Alignment {
  Eigen::Isometry3d T_ref_map = Eigen::Isometry3d::Identity();  // maps the moving map into the reference
  double rms = 0;      // point-to-plane residual of the partners at finalDistance, metres
  double overlap = 0;  // share of the moving map's voxels with a partner within finalDistance
  int iterations = 0;
};

// Point-to-plane ICP of `moving` onto `reference` from `initial`. InputError "maps do not overlap"
// when fewer than minOverlap of the moving voxels find a partner.
Alignment alignMaps(const std::vector<MapPoint>& reference, const std::vector<MapPoint>& moving,
                    const Eigen::Isometry3d& initial, const AlignOptions& options);

std::vector<MapPoint> transformMap(const std::vector<MapPoint>& points, const Eigen::Isometry3d& T);

struct TemperatureChange {
  std::vector<float> change;  // per voxel of `later`: later - earlier (K); NaN without partner or temperature
  double matched = 0;         // share of `later` voxels with a partner within maxDistance
  std::size_t compared = 0;   // voxels with a finite change
  double meanAbs = 0, medianAbs = 0, p95Abs = 0, mean = 0;  // over the compared voxels (K)
};

// Both maps in the same frame; the partner is the nearest voxel of `earlier` within maxDistance.
TemperatureChange temperatureChange(const std::vector<MapPoint>& earlier, const std::vector<MapPoint>& later,
                                    double maxDistance);

// The q-quantile (0..1) of the finite temperatures of all maps; NaN when there are none.
float temperatureQuantile(const std::vector<const std::vector<MapPoint>*>& maps, double q);

struct GridSession {
  std::string label;
  const std::vector<MapPoint>* points = nullptr;  // in the reference frame
};

struct GridOptions {
  RenderMode mode = RenderMode::Temperature;
  std::vector<std::string> views{"iso", "front"};  // one row each
  int cellWidth = 640, cellHeight = 480;
  std::pair<float, float> range{0.0f, 1.0f};  // the shared temperature scale
  double voxelSize = 0.05;
};

// One row per view, one column per session, every cell from the same camera (framed on the first
// session) and the same temperature scale; the session's label and the view name in each cell.
Snapshot renderCompareGrid(gpu::Context& context, const std::vector<GridSession>& sessions, const GridOptions& options);

}  // namespace thermomap::host

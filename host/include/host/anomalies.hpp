#pragma once
// The semantic layer: hot and cold anomalies as 3D clusters of voxels. A voxel counts with at
// least minObservations thermal samples. It is hot when its share of hot samples (the fusion's
// adaptive threshold, relative to each frame) reaches hotProbability and its mean temperature
// lies hotDeltaK above the mean of the observed voxels within about coldRadius (so a sunlit
// floor, the warmest thing in view, is not an anomaly); it is cold when its mean lies coldDeltaK
// below that mean (seepage, damp). Hot and cold voxels are grouped by 26-connectivity; clusters with
// fewer than minVoxels voxels are dropped.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "gpu/voxel_map.hpp"
#include "host/pipeline_config.hpp"

namespace thermomap::host {

struct Anomaly {
  int id = 0;
  std::string kind;  // "hot" or "cold"
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), boxMin = Eigen::Vector3d::Zero(), boxMax = Eigen::Vector3d::Zero();
  double areaM2 = 0;           // voxels x voxel face (a surface one voxel thick)
  double maxC = 0, meanC = 0;  // cold anomalies: maxC is the coldest voxel's mean
  double surroundingC = 0;     // mean temperature of the surroundings
  int voxels = 0;
  int views = 0;               // thermal samples of the cluster's most observed voxel
  double firstSeenS = 0, lastSeenS = 0;  // seconds since the map's epoch
};

std::vector<Anomaly> findAnomalies(const std::vector<gpu::VoxelRecord>& voxels, double voxelSize,
                                   const AnomalyConfig& config);
void writeAnomaliesJson(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies);
void writeAnomaliesCsv(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies);
std::vector<Anomaly> readAnomaliesJson(const std::filesystem::path& path);

}  // namespace thermomap::host

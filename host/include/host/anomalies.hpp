#pragma once
// The semantic layer: hot and cold anomalies as 3D clusters of voxels. A voxel counts with at
// least minObservations thermal samples. Its surroundings are the observed voxels of the same
// surface (the normal's dominant axis, and within 0.25-0.5 m along it; at edges and corners:
// all) in a box of about 3 coldRadius around it. A voxel is hot when its share of hot samples
// (the fusion's adaptive threshold, relative to each frame) reaches hotProbability and it lies
// hotDeltaK above the surroundings' upper quartile (a sunlit floor, the warmest thing in view,
// is not an anomaly, nor is either side of a sun-shade edge), or when it lies hotStrongDeltaK
// above that quartile whatever the frames said. It is cold when it lies coldDeltaK below their
// lower quartile inside a plain surface (seepage, damp; not edges and corners, which mix faces,
// nor a surface's rim, whose thermal pixels mix with the background). Hot and cold voxels are
// grouped by 26-connectivity; clusters with fewer than minVoxels are dropped, those at most
// mergeGap apart are joined into one, and dropped are those
// that do not stand out against their own ring (AnomalyConfig::ringM: beyond its quartiles by
// hotRingDeltaK or coldRingDeltaK; a cold one also no brighter in RGB). Then cold lines (cracks,
// shape "line"): among the other voxels of plain surfaces, those at least lineDeltaK cooler than
// the surface on both sides across them and no brighter than lineMaxLuminanceRatio of the darker
// side in RGB, lineBelowK below the lower quartile of the surface within 0.5 m, and clear of
// structures standing off the surface; clustered
// and joined as above, a cluster is a line when it reaches lineMinLengthM along its main axis
// and touches no cold region (which already reports it).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gpu/voxel_map.hpp"
#include "host/georef.hpp"
#include "host/map_point.hpp"
#include "host/pipeline_config.hpp"
#include "host/surface.hpp"

namespace thermomap::host {

// The camera frame that saw an anomaly best (host/camera_evidence.hpp), as anomalies.json's best_view.
struct AnomalyView {
  std::uint64_t frame = 0;  // thermal frames before it
  double timeS = 0;         // seconds since the map's epoch
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  // the thermal camera's position...
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // ...and orientation (R_W_T)
  double distanceM = 0, incidenceDeg = 0;
  double spotC = 0;         // the hottest (cold: coldest) apparent degrees C inside its outline
};

struct Anomaly {
  int id = 0;
  std::string kind;  // "hot" or "cold"
  std::string shape = "region";  // "region", or "line": a thin cold line (a crack)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), boxMin = Eigen::Vector3d::Zero(), boxMax = Eigen::Vector3d::Zero();
  double areaM2 = 0;           // voxels x voxel face (a surface one voxel thick)
  double maxC = 0, meanC = 0;  // cold anomalies: maxC is the coldest voxel's mean
  double surroundingC = 0;     // median temperature of the surroundings
  int voxels = 0;
  int views = 0;               // thermal samples of the cluster's most observed voxel
  double firstSeenS = 0, lastSeenS = 0;  // seconds since the map's epoch
  // The surface's mean normal (unit; zero where its voxels have none), towards the viewpoints
  // once orientNormals has run.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::optional<AnomalyView> bestView;
};

// anomalyOf (optional): per point, the id of the anomaly it belongs to, 0 for none.
std::vector<Anomaly> findAnomalies(const std::vector<MapPoint>& points, const std::vector<LocalSurface>& surfaces,
                                   double voxelSize, const AnomalyConfig& config, std::vector<int>* anomalyOf = nullptr);
// The same on the map's voxel records (their centroids and local surfaces computed here).
std::vector<Anomaly> findAnomalies(const std::vector<gpu::VoxelRecord>& voxels, double voxelSize,
                                   const AnomalyConfig& config);
// With a georeference, each anomaly also gives its positions in the CRS (host/georef_json.hpp).
void writeAnomaliesJson(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies,
                        const Georeference* georef = nullptr);
void writeAnomaliesCsv(const std::filesystem::path& path, const std::vector<Anomaly>& anomalies);
std::vector<Anomaly> readAnomaliesJson(const std::filesystem::path& path);
// The anomalies in another frame: centroids moved, boxes around the moved corners, normals turned.
void transformAnomalies(const Eigen::Isometry3d& T, std::vector<Anomaly>& anomalies);
// Each normal turned to face the nearest of the viewpoints (where the sensors saw it from).
void orientNormals(std::vector<Anomaly>& anomalies, const std::vector<Eigen::Vector3d>& viewpoints);

}  // namespace thermomap::host

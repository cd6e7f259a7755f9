#pragma once
// Adaptive voxel map (after VoxelMap, Yuan et al. 2022): hashed root voxels, each an octree
// that splits until its points fit a plane. A plane carries the covariance of its normal and
// centre, propagated from every point's own covariance (range and bearing noise), so
// point-to-plane residuals can be weighted by how well the plane is known.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

namespace thermomap::estimator {

struct VoxelMapOptions {
  double voxelSize = 1.0;         // root voxel edge (m)
  int maxDepth = 2;               // octree levels below a root (leaf edge voxelSize / 2^depth)
  int minPoints = 6;              // points a node needs before it fits a plane
  double planarity = 0.0016;      // planar when the smallest eigenvalue of the scatter is below (m^2)
  int refitAfter = 5;             // new points before a plane is fitted again (or 1/4 of its points)
  int maxPointsPerVoxel = 100;    // a node with this many points stops updating (memory cap)
  double maxDistance = 120.0;     // root voxels farther than this from the sensor are dropped (m)
};

struct MapPoint {
  Eigen::Vector3d p;  // world frame
  Eigen::Matrix3d cov;
};

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covNormal = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d covCentre = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d covNormalCentre = Eigen::Matrix3d::Zero();  // E[dn dc^T]
  double minEigen = 0;  // smallest scatter eigenvalue (m^2)
  double radius = 0;    // in-plane extent: 3 sqrt(largest eigenvalue)
  int points = 0;
  bool valid = false;
  // Variance of the point-to-plane distance of p due to the plane's own uncertainty.
  double distanceVariance(const Eigen::Vector3d& p) const;
};

// Least-squares plane of the points with its covariance (first-order perturbation of the
// smallest eigenvector and of the centroid). valid when the points are planar.
Plane fitPlane(const std::vector<MapPoint>& points, double planarity);

struct PlaneMatch {
  const Plane* plane = nullptr;
  double residual = 0;  // signed distance n . (p - c)
  double variance = 0;  // plane part + the point's own, along the normal
};

class VoxelMap {
 public:
  explicit VoxelMap(const VoxelMapOptions& options = {});
  ~VoxelMap();
  VoxelMap(VoxelMap&&) noexcept;
  VoxelMap& operator=(VoxelMap&&) noexcept;

  void insert(const std::vector<MapPoint>& points);  // incremental; refits touched nodes
  // Best plane for p (its own voxel and the neighbours it is near), passing |r| < gate sigma.
  bool match(const Eigen::Vector3d& p, const Eigen::Matrix3d& cov, double gate, PlaneMatch& out) const;
  void dropFarVoxels(const Eigen::Vector3d& centre);  // beyond options.maxDistance

  std::size_t rootVoxels() const;
  std::size_t planes() const;       // valid planes over all leaves
  std::size_t storedPoints() const;  // points kept for refits (bounded by the cap)
  bool empty() const { return rootVoxels() == 0; }
  std::vector<Eigen::Vector3f> planeCentres() const;  // one per valid plane (a downsampled map)

  struct Node;

 private:
  VoxelMapOptions options_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Node>> roots_;
};

}  // namespace thermomap::estimator

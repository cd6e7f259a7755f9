#include "host/levelling.hpp"

#include <Eigen/Geometry>

namespace thermomap::host {

void levelPoints(const Eigen::Matrix3d& R_G_W, std::vector<MapPoint>& points) {
  for (MapPoint& p : points) {
    const Eigen::Vector3d x = R_G_W * Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    p.position = glm::vec3(float(x.x()), float(x.y()), float(x.z()));
  }
}

void levelAnomalies(const Eigen::Matrix3d& R_G_W, std::vector<Anomaly>& anomalies) {
  for (Anomaly& a : anomalies) {
    a.centroid = R_G_W * a.centroid;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d c((corner & 1 ? a.boxMax : a.boxMin).x(), (corner & 2 ? a.boxMax : a.boxMin).y(),
                              (corner & 4 ? a.boxMax : a.boxMin).z());
      lo = lo.cwiseMin(R_G_W * c);
      hi = hi.cwiseMax(R_G_W * c);
    }
    a.boxMin = lo;
    a.boxMax = hi;
  }
}

Trajectory levelled(const Eigen::Matrix3d& R_G_W, const Trajectory& T_W_I) {
  Eigen::Isometry3d T_G_W = Eigen::Isometry3d::Identity();
  T_G_W.linear() = R_G_W;
  Trajectory out;
  for (const StampedPose& p : T_W_I.poses()) out.append(p.stamp, T_G_W * p.T);
  return out;
}

}  // namespace thermomap::host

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
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_G_W;
  transformAnomalies(T, anomalies);
}

Trajectory levelled(const Eigen::Matrix3d& R_G_W, const Trajectory& T_W_I) {
  Eigen::Isometry3d T_G_W = Eigen::Isometry3d::Identity();
  T_G_W.linear() = R_G_W;
  Trajectory out;
  for (const StampedPose& p : T_W_I.poses()) out.append(p.stamp, T_G_W * p.T);
  return out;
}

}  // namespace thermomap::host

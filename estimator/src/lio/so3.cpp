#include "estimator/lio/so3.hpp"

#include <algorithm>
#include <cmath>

namespace thermomap::estimator::so3 {

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

Eigen::Matrix3d exp(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = hat(w);
  if (theta2 < 1e-12) return Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
  const double theta = std::sqrt(theta2);
  return Eigen::Matrix3d::Identity() + std::sin(theta) / theta * W + (1 - std::cos(theta)) / theta2 * W * W;
}

Eigen::Vector3d log(const Eigen::Matrix3d& R) {
  const double c = std::clamp(0.5 * (R.trace() - 1), -1.0, 1.0);
  const double theta = std::acos(c);
  const Eigen::Vector3d v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  if (theta < 1e-6) return 0.5 * v;
  if (M_PI - theta < 1e-4) {
    // Near pi the antisymmetric part vanishes: the axis is the column of R + I with the
    // largest norm.
    const Eigen::Matrix3d B = 0.5 * (R + Eigen::Matrix3d::Identity());
    int k = 0;
    B.diagonal().maxCoeff(&k);
    Eigen::Vector3d axis = B.col(k) / std::sqrt(std::max(B(k, k), 1e-12));
    if (axis.dot(v) < 0) axis = -axis;
    return theta * axis.normalized();
  }
  return theta / (2 * std::sin(theta)) * v;
}

Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = hat(w);
  if (theta2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 6.0;
  const double theta = std::sqrt(theta2);
  return Eigen::Matrix3d::Identity() - (1 - std::cos(theta)) / theta2 * W + (theta - std::sin(theta)) / (theta2 * theta) * W * W;
}

Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = hat(w);
  if (theta2 < 1e-10) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 12.0;
  const double theta = std::sqrt(theta2);
  const double k = 1 / theta2 - (1 + std::cos(theta)) / (2 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() + 0.5 * W + k * W * W;
}

Eigen::Matrix3d normalise(const Eigen::Matrix3d& R) { return Eigen::Quaterniond(R).normalized().toRotationMatrix(); }

}  // namespace thermomap::estimator::so3

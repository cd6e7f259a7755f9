#include "core/trajectory_eval.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace thermomap {

Eigen::Isometry3d alignSE3(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  const auto n = static_cast<double>(from.size());
  Eigen::Vector3d mf = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) mf += from[i], mt += to[i];
  mf /= n, mt /= n;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) C += (to[i] - mt) * (from[i] - mf).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S(2, 2) = -1;  // no reflection
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * S * svd.matrixV().transpose();
  T.translation() = mt - T.linear() * mf;
  return T;
}

TrajectoryEvaluation evaluateTrajectory(const Trajectory& estimate, const Trajectory& truth) {
  std::vector<Eigen::Isometry3d> est, ref;
  for (const StampedPose& p : estimate.poses()) {
    if (const auto t = truth.at(p.stamp)) {
      est.push_back(p.T);
      ref.push_back(*t);
    }
  }
  if (est.size() < 3)
    throw InputError("eval-trajectory: only " + std::to_string(est.size()) +
                     " estimate poses lie inside the truth's time span (need at least 3)");
  std::vector<Eigen::Vector3d> from, to;
  for (std::size_t i = 0; i < est.size(); ++i) from.push_back(est[i].translation()), to.push_back(ref[i].translation());
  TrajectoryEvaluation e;
  e.matched = static_cast<int>(est.size());
  e.T_truth_estimate = alignSE3(from, to);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : to) mean += p;
  mean /= static_cast<double>(to.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : to) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(to.size());
  e.planarSpread = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues()[1]));
  double sum2 = 0, rot2 = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const Eigen::Isometry3d aligned = e.T_truth_estimate * est[i];
    const double d = (aligned.translation() - ref[i].translation()).norm();
    sum2 += d * d;
    e.ateMax = std::max(e.ateMax, d);
    const double angle = Eigen::AngleAxisd(aligned.linear().transpose() * ref[i].linear()).angle();
    rot2 += angle * angle;
    if (i > 0) e.pathLength += (ref[i].translation() - ref[i - 1].translation()).norm();
  }
  e.ateRmse = std::sqrt(sum2 / static_cast<double>(est.size()));
  e.rotationRmseDeg = std::sqrt(rot2 / static_cast<double>(est.size())) * 180.0 / M_PI;
  const Eigen::Vector3d motionEst = (est.front().inverse() * est.back()).translation();
  const Eigen::Vector3d motionRef = (ref.front().inverse() * ref.back()).translation();
  e.driftPercent = e.pathLength > 0 ? 100.0 * (motionEst - motionRef).norm() / e.pathLength : 0.0;
  return e;
}

}  // namespace thermomap

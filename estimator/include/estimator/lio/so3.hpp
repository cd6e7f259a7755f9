#pragma once
// SO(3) helpers for the error-state filter: rotations are perturbed on the right,
// R = R_hat * Exp(dtheta), so rotation errors live in the body frame.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace thermomap::estimator::so3 {

Eigen::Matrix3d hat(const Eigen::Vector3d& w);  // [w]x, hat(a) * b = a x b
Eigen::Matrix3d exp(const Eigen::Vector3d& w);  // Rodrigues; exact to second order near 0
Eigen::Vector3d log(const Eigen::Matrix3d& R);  // inverse of exp for angles below pi
// Right Jacobian: exp(w + d) ~ exp(w) exp(Jr(w) d); its inverse maps log increments back.
Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& w);
Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& w);
// Re-orthonormalises an accumulated rotation (products of many exp() drift off SO(3)).
Eigen::Matrix3d normalise(const Eigen::Matrix3d& R);

}  // namespace thermomap::estimator::so3

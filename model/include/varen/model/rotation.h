#pragma once
// Axis-angle rotations and their analytic derivatives, stable at and near the zero rotation.
//
// An axis-angle vector theta (radians) rotates by |theta| about theta / |theta|, right-handed.
// Near |theta| = 0 the closed forms lose precision, so every coefficient switches to its Taylor
// series below |theta| = 1e-2 (truncation error below 1e-13 there).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace varen::model {

// Rodrigues' formula: the 3 x 3 rotation matrix of `theta`.
Eigen::Matrix3d rotation_matrix(const Eigen::Vector3d& theta);

// The inverse of rotation_matrix: the axis-angle vector of the rotation `R` (orthonormal,
// det +1), of length in [0, pi]. Computed through Eigen::AngleAxisd (matrix to quaternion to
// angle and axis), so it matches Eigen's conversion bit for bit.
Eigen::Vector3d axis_angle(const Eigen::Matrix3d& R);

// The axis-angle vector of the unit quaternion `q` (normalise it first), of length in [0, pi].
Eigen::Vector3d axis_angle(const Eigen::Quaterniond& q);

// The rotation matrix of `theta` and its three partial derivatives dR / dtheta_a, a = 0, 1, 2.
struct RotationWithDerivatives {
  Eigen::Matrix3d R;
  std::array<Eigen::Matrix3d, 3> dR;
};
RotationWithDerivatives rotation_matrix_with_derivatives(const Eigen::Vector3d& theta);

// The spatial Jacobian (left Jacobian of SO(3)) of `theta`: column a is the axis omega_a with
// dR/dtheta_a * R^T = [omega_a]_x. A point p rotated by R moves as d(R p)/dtheta_a = omega_a x (R p).
Eigen::Matrix3d rotation_spatial_jacobian(const Eigen::Vector3d& theta);

// The unit quaternion of `theta`, real part first: (cos(t/2), sin(t/2) theta / t), t = |theta|.
// This is the feature of the VAREN muscle deformer (FORMATS.md section 2).
Eigen::Vector4d quaternion_wxyz(const Eigen::Vector3d& theta);

// The quaternion of `theta` (w, x, y, z) and its 4 x 3 derivative d q / d theta.
struct QuaternionWithDerivative {
  Eigen::Vector4d q;
  Eigen::Matrix<double, 4, 3> dq;
};
QuaternionWithDerivative quaternion_wxyz_with_derivative(const Eigen::Vector3d& theta);

// The cross-product matrix [v]_x with [v]_x w = v x w.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d K;
  K << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return K;
}

}  // namespace varen::model

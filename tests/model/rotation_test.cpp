#include "varen/model/rotation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace varen::model {
namespace {

// Angles on both sides of the series switch (1e-2), at zero, tiny, ordinary and near pi.
const std::vector<Eigen::Vector3d>& test_angles() {
  static const std::vector<Eigen::Vector3d> angles{Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d(1e-9, -2e-9, 0.5e-9),
                                                   Eigen::Vector3d(3e-4, 1e-4, -2e-4),
                                                   Eigen::Vector3d(0.006, -0.007, 0.003),
                                                   Eigen::Vector3d(0.008, 0.006, 0.0001),
                                                   Eigen::Vector3d(0.3, -0.2, 0.9),
                                                   Eigen::Vector3d(-1.2, 0.4, 2.1),
                                                   Eigen::Vector3d(0.0, 3.1, 0.0)};
  return angles;
}

Eigen::Matrix3d angle_axis_matrix(const Eigen::Vector3d& theta) {
  if (theta.norm() == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(theta.norm(), theta.normalized()).toRotationMatrix();
}

TEST(Rotation, MatrixMatchesEigenAngleAxis) {
  for (const Eigen::Vector3d& theta : test_angles()) {
    EXPECT_LT((rotation_matrix(theta) - angle_axis_matrix(theta)).norm(), 1e-15) << theta.transpose();
    EXPECT_LT((rotation_matrix_with_derivatives(theta).R - angle_axis_matrix(theta)).norm(), 1e-15);
  }
}

TEST(Rotation, QuaternionIsRealPartFirstAndMatchesEigen) {
  for (const Eigen::Vector3d& theta : test_angles()) {
    const Eigen::Quaterniond q = theta.norm() == 0.0
                                     ? Eigen::Quaterniond::Identity()
                                     : Eigen::Quaterniond(Eigen::AngleAxisd(theta.norm(), theta.normalized()));
    EXPECT_LT((quaternion_wxyz(theta) - Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())).norm(), 1e-15)
        << theta.transpose();
  }
}

// Both inverses give back the vector the rotation was made from (every test angle is below pi).
TEST(Rotation, AxisAngleInvertsMatrixAndQuaternion) {
  for (const Eigen::Vector3d& theta : test_angles()) {
    const Eigen::Vector4d q = quaternion_wxyz(theta);
    EXPECT_LT((axis_angle(rotation_matrix(theta)) - theta).norm(), 1e-8) << theta.transpose();
    EXPECT_LT((axis_angle(Eigen::Quaterniond(q[0], q[1], q[2], q[3])) - theta).norm(), 1e-14) << theta.transpose();
  }
}

// Central differences with step h have error ~h^2 |f'''| + eps / h; h = 1e-5 gives ~1e-10 here.
TEST(Rotation, DerivativesMatchCentralDifferences) {
  const double h = 1e-5;
  for (const Eigen::Vector3d& theta : test_angles()) {
    const RotationWithDerivatives R = rotation_matrix_with_derivatives(theta);
    const QuaternionWithDerivative q = quaternion_wxyz_with_derivative(theta);
    const Eigen::Matrix3d spatial = rotation_spatial_jacobian(theta);
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d step = h * Eigen::Vector3d::Unit(a);
      const Eigen::Matrix3d dR = (angle_axis_matrix(theta + step) - angle_axis_matrix(theta - step)) / (2 * h);
      EXPECT_LT((R.dR[a] - dR).norm(), 1e-9) << theta.transpose() << " axis " << a;
      const Eigen::Vector4d dq = (quaternion_wxyz(theta + step) - quaternion_wxyz(theta - step)) / (2 * h);
      EXPECT_LT((q.dq.col(a) - dq).norm(), 1e-9) << theta.transpose() << " axis " << a;
      // dR/dtheta_a R^T = [omega_a]_x.
      EXPECT_LT((R.dR[a] * R.R.transpose() - skew(spatial.col(a))).norm(), 1e-13) << theta.transpose();
    }
  }
}

}  // namespace
}  // namespace varen::model

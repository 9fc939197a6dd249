// SMPL pose blend shapes: a linear function of the non-root joints' (R - I).
#include "evaluation.h"
#include "varen/model/rotation.h"

namespace varen::model::detail {

Eigen::VectorXd pose_feature(const Kinematics& kinematics) {
  const int J = static_cast<int>(kinematics.local_R.size());
  Eigen::VectorXd feature(9 * (J - 1));
  for (int k = 1; k < J; ++k) {
    const Eigen::Matrix3d offset = kinematics.local_R[k] - Eigen::Matrix3d::Identity();
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) feature[9 * (k - 1) + 3 * row + col] = offset(row, col);
  }
  return feature;
}

void set_pose_blend_shape_derivatives(const Params& params, const Eigen::Ref<const Eigen::MatrixXd>& posedir_rows,
                                      const ParameterLayout& layout, RowMatrixXd& rest_jacobian) {
  const int J = layout.num_joints;
  const Eigen::Index rows = posedir_rows.rows();
  for (int k = 1; k < J; ++k) {
    // Column a of d_feature = vec(dR_k / dtheta_a), row-major like the feature itself.
    const RotationWithDerivatives rotation = rotation_matrix_with_derivatives(joint_axis_angle(params, k));
    Eigen::Matrix<double, 9, 3> d_feature;
    for (int a = 0; a < 3; ++a)
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) d_feature(3 * row + col, a) = rotation.dR[a](row, col);
    rest_jacobian.block(0, layout.rotation(k), rows, 3).noalias() = posedir_rows.middleCols<9>(9 * (k - 1)) * d_feature;
  }
}

}  // namespace varen::model::detail

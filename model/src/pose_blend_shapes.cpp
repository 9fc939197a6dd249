// SMPL pose blend shapes: a linear function of the non-root joints' (R - I).
#include "evaluation.h"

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

}  // namespace varen::model::detail

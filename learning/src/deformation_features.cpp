#include "varen/learning/deformation_features.h"

#include <string>

#include "varen/model/error.h"
#include "varen/model/rotation.h"

namespace varen::learning {
namespace {

void check_pose(const model::Params& params, int num_joints) {
  if (num_joints < 1 || params.body_pose.rows() != num_joints - 1)
    throw Error("params: body_pose has " + std::to_string(params.body_pose.rows()) + " rows, expected " +
                std::to_string(num_joints - 1) + " (the model's joints but the root)");
}

}  // namespace

Eigen::VectorXd muscle_features(const model::Params& params, int num_joints) {
  check_pose(params, num_joints);
  const int pose = 4 * (num_joints - 1);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(pose + 2);
  for (int k = 1; k < num_joints; ++k)
    b.segment<4>(4 * (k - 1)) = model::quaternion_wxyz(params.body_pose.row(k - 1).transpose());
  for (int i = 0; i < 2 && i < params.betas.size(); ++i) b[pose + i] = params.betas[i];
  return b;
}

Eigen::VectorXd pose_blend_features(const model::Params& params, int num_joints) {
  check_pose(params, num_joints);
  Eigen::VectorXd feature(9 * (num_joints - 1));
  for (int k = 1; k < num_joints; ++k) {
    const Eigen::Matrix3d offset =
        model::rotation_matrix(params.body_pose.row(k - 1).transpose()) - Eigen::Matrix3d::Identity();
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) feature[9 * (k - 1) + 3 * row + col] = offset(row, col);
  }
  return feature;
}

}  // namespace varen::learning

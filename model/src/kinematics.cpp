// The skeleton: rest joints regressed from the shaped template, and the kinematic chain.
#include "evaluation.h"
#include "varen/model/rotation.h"

namespace varen::model::detail {

Eigen::Vector3d joint_axis_angle(const Params& params, int joint) {
  return joint == 0 ? params.global_orient : Eigen::Vector3d(params.body_pose.row(joint - 1).transpose());
}

Eigen::MatrixX3d regress_joints(const BodyModel& model, const Eigen::VectorXd& betas) {
  const int J = model.num_joints();
  Eigen::MatrixX3d joints = Eigen::MatrixX3d::Zero(J, 3);
  for (int j = 0; j < J; ++j) {
    for (SparseRowMatrix::InnerIterator it(model.J_regressor, j); it; ++it) {
      const Eigen::Index v = it.col();
      Eigen::Vector3d shaped = model.v_template.row(v).transpose() + model.shapedirs.middleRows<3>(3 * v) * betas;
      if (model.personal_shape.rows() > 0) shaped += model.personal_shape.row(v).transpose();
      joints.row(j) += it.value() * shaped.transpose();
    }
  }
  return joints;
}

RowMatrixXd regress_joint_shapedirs(const BodyModel& model) {
  const int J = model.num_joints();
  RowMatrixXd out = RowMatrixXd::Zero(3 * J, model.num_betas());
  for (int j = 0; j < J; ++j)
    for (SparseRowMatrix::InnerIterator it(model.J_regressor, j); it; ++it)
      out.middleRows<3>(3 * j) += it.value() * model.shapedirs.middleRows<3>(3 * it.col());
  return out;
}

Kinematics pose_chain(const BodyModel& model, const Params& params, const Eigen::MatrixX3d& rest_joints) {
  const int J = model.num_joints();
  Kinematics k;
  k.local_R.resize(J);
  k.world_R.resize(J);
  k.world_t.resize(J);
  k.skin_t.resize(J);
  for (int j = 0; j < J; ++j) {
    k.local_R[j] = rotation_matrix(joint_axis_angle(params, j));
    const Eigen::Vector3d rest = rest_joints.row(j).transpose();
    const int parent = model.parents[j];
    if (parent < 0) {
      k.world_R[j] = k.local_R[j];
      k.world_t[j] = rest + params.transl;
    } else {
      k.world_R[j] = k.world_R[parent] * k.local_R[j];
      k.world_t[j] = k.world_t[parent] + k.world_R[parent] * (rest - rest_joints.row(parent).transpose());
    }
    k.skin_t[j] = k.world_t[j] - k.world_R[j] * rest;
  }
  return k;
}

}  // namespace varen::model::detail

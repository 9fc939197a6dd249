#include "varen/tools/builder/limb_scaling.h"

#include "varen/model/error.h"

namespace varen::tools {

Eigen::VectorXd limb_scaling_direction(const model::BodyModel& model, const LimbScaling& limb) {
  if (limb.joints.empty()) throw Error("limb scaling '" + limb.name + "': no joints to scale");
  const int J = model.num_joints();
  std::vector<bool> scaled(J, false);
  for (const std::string& joint : limb.joints) {
    try {
      scaled[model.joint_index(joint)] = true;
    } catch (const Error& error) {
      throw Error("limb scaling '" + limb.name + "': " + error.what());
    }
  }
  const Eigen::MatrixX3d J0 = model.J_regressor * model.v_template;
  const Eigen::Matrix3d stretch = limb.scale * limb.axes.asDiagonal().toDenseMatrix();  // S_k - I

  Eigen::MatrixX3d shift = Eigen::MatrixX3d::Zero(J, 3);       // d(k)
  Eigen::MatrixX3d cumulative = Eigen::MatrixX3d::Zero(J, 3);  // J_s(k)
  for (int k = 0; k < J; ++k) {                                // parents come before their children
    const Eigen::Matrix3d part_stretch = scaled[k] ? stretch : Eigen::Matrix3d::Zero();
    const Eigen::RowVector3d scaled_joint = J0.row(k) + (part_stretch * J0.row(k).transpose()).transpose();
    shift.row(k) = cumulative.row(k) + J0.row(k) - scaled_joint;
    for (int c = k + 1; c < J; ++c) {
      if (model.parents[c] != k) continue;
      cumulative.row(c) = shift.row(k) + (part_stretch * J0.row(c).transpose()).transpose();
    }
  }

  Eigen::VectorXd direction = Eigen::VectorXd::Zero(3 * model.num_vertices());
  for (int v = 0; v < model.num_vertices(); ++v) {
    const Eigen::Vector3d x = model.v_template.row(v).transpose();
    Eigen::Vector3d moved = Eigen::Vector3d::Zero();
    for (model::SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it) {
      const int k = static_cast<int>(it.col());
      if (scaled[k])
        moved += it.value() * (stretch * x + shift.row(k).transpose());
      else
        moved += it.value() * shift.row(k).transpose();
    }
    direction.segment<3>(3 * v) = moved;
  }
  return direction;
}

}  // namespace varen::tools

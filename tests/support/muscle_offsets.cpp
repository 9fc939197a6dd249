#include "support/muscle_offsets.h"

#include "varen/model/rotation.h"

namespace varen::testing {

Eigen::MatrixX3d muscle_offsets(const model::BodyModel& model, const Eigen::MatrixX3d& body_pose, double beta0,
                                double beta1) {
  const int J = model.num_joints();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(4 * (J - 1) + 2);
  for (int k = 1; k < J; ++k) b.segment<4>(4 * (k - 1)) = model::quaternion_wxyz(body_pose.row(k - 1).transpose());
  b(4 * (J - 1)) = beta0;
  b(4 * (J - 1) + 1) = beta1;
  Eigen::MatrixX3d dv = Eigen::MatrixX3d::Zero(model.num_vertices(), 3);
  const auto& muscles = *model.muscles;
  for (int i = 0; i < muscles.num_muscles(); ++i) {
    const Eigen::VectorXd beta = muscles.A.row(i).cwiseProduct(muscles.W_m.row(i)).transpose().cwiseProduct(b);
    const Eigen::VectorXd offsets = muscles.decoders[i] * beta;
    for (size_t r = 0; r < muscles.vertex_lists[i].size(); ++r) {
      dv.row(muscles.vertex_lists[i][r]) += offsets.segment<3>(3 * r).transpose();
    }
  }
  return dv;
}

}  // namespace varen::testing

// The VAREN muscle deformer (FORMATS.md section 2): dv[I_i] = D_i (M_i o b), M = A o W_m.
#include "evaluation.h"
#include "varen/model/rotation.h"

namespace varen::model::detail {

Eigen::VectorXd muscle_feature(const Params& params, const Eigen::VectorXd& betas, int num_joints) {
  Eigen::VectorXd b(4 * (num_joints - 1) + 2);
  for (int k = 1; k < num_joints; ++k) b.segment<4>(4 * (k - 1)) = quaternion_wxyz(joint_axis_angle(params, k));
  b[4 * (num_joints - 1)] = betas[0];
  b[4 * (num_joints - 1) + 1] = betas[1];
  return b;
}

void add_muscle_offsets(const MuscleDeformer& muscles, const VertexSelection& selection,
                        const Eigen::VectorXd& feature, Eigen::VectorXd& rest) {
  std::vector<int> needed;  // Decoder rows r (vertex vertex_lists[i][r]) the selection uses.
  for (int i = 0; i < muscles.num_muscles(); ++i) {
    const std::vector<int>& list = muscles.vertex_lists[i];
    needed.clear();
    for (size_t r = 0; r < list.size(); ++r)
      if (selection.slot[list[r]] >= 0) needed.push_back(static_cast<int>(r));
    if (needed.empty()) continue;
    const Eigen::VectorXd weights = muscles.A.row(i).cwiseProduct(muscles.W_m.row(i)).transpose().cwiseProduct(feature);
    const Eigen::MatrixXd& decoder = muscles.decoders[i];
    // The decoder is column-major: one product over all its rows streams memory; a few
    // scattered rows are cheaper one by one.
    if (4 * needed.size() >= list.size()) {
      const Eigen::VectorXd dv = decoder * weights;
      for (int r : needed) rest.segment<3>(3 * selection.slot[list[r]]) += dv.segment<3>(3 * r);
    } else {
      for (int r : needed)
        rest.segment<3>(3 * selection.slot[list[r]]) += decoder.middleRows<3>(3 * r) * weights;
    }
  }
}

}  // namespace varen::model::detail

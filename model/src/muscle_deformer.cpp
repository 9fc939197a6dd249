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

void add_muscle_offset_derivatives(const MuscleDeformer& muscles, const VertexSelection& selection, const Params& params,
                                   const ParameterLayout& layout, RowMatrixXd& rest_jacobian) {
  const int J = layout.num_joints;
  const int pose_features = 4 * (J - 1);
  // d b / d theta_k is the 4 x 3 quaternion derivative in rows 4 (k - 1) .. 4 (k - 1) + 3.
  std::vector<Eigen::Matrix<double, 4, 3>> dq(J);
  for (int k = 1; k < J; ++k) dq[k] = quaternion_wxyz_with_derivative(joint_axis_angle(params, k)).dq;

  std::vector<int> needed;
  Eigen::MatrixXd gathered, derivative;  // Reused across muscles: 3n x (3 (J - 1) + 2), column-major.
  for (int i = 0; i < muscles.num_muscles(); ++i) {
    const std::vector<int>& list = muscles.vertex_lists[i];
    needed.clear();
    for (size_t r = 0; r < list.size(); ++r)
      if (selection.slot[list[r]] >= 0) needed.push_back(static_cast<int>(r));
    if (needed.empty()) continue;
    // d dv / d b = D_i diag(M_i), and b depends on theta_k through 4 columns only.
    const Eigen::VectorXd m = muscles.A.row(i).cwiseProduct(muscles.W_m.row(i)).transpose();
    const bool all_rows = 4 * needed.size() >= list.size();
    if (!all_rows) {
      gathered.resize(3 * needed.size(), muscles.num_features());
      for (size_t n = 0; n < needed.size(); ++n) gathered.middleRows<3>(3 * n) = muscles.decoders[i].middleRows<3>(3 * needed[n]);
    }
    const Eigen::MatrixXd& decoder = all_rows ? muscles.decoders[i] : gathered;
    derivative.resize(decoder.rows(), 3 * (J - 1) + 2);
    for (int k = 1; k < J; ++k) {
      const Eigen::Matrix<double, 4, 3> scaled = m.segment<4>(4 * (k - 1)).asDiagonal() * dq[k];
      derivative.middleCols<3>(3 * (k - 1)).noalias() = decoder.middleCols<4>(4 * (k - 1)) * scaled;
    }
    derivative.col(3 * (J - 1)) = m[pose_features] * decoder.col(pose_features);
    derivative.col(3 * (J - 1) + 1) = m[pose_features + 1] * decoder.col(pose_features + 1);
    for (size_t n = 0; n < needed.size(); ++n) {
      const int row = 3 * (all_rows ? needed[n] : static_cast<int>(n));
      const int u = selection.slot[list[needed[n]]];
      rest_jacobian.block(3 * u, layout.rotation(1), 3, 3 * (J - 1)) += derivative.block(row, 0, 3, 3 * (J - 1));
      rest_jacobian.block<3, 2>(3 * u, layout.betas()) += derivative.block<3, 2>(row, 3 * (J - 1));
    }
  }
}

}  // namespace varen::model::detail

// The VAREN muscle deformer (FORMATS.md section 2): dv[I_i] = D_i (M_i o b), M = A o W_m.
#include <algorithm>

#include "evaluation.h"
#include "weighted_columns.h"
#include "varen/model/rotation.h"

namespace varen::model::detail {

Eigen::VectorXd muscle_feature(const Params& params, const Eigen::VectorXd& betas, int num_joints) {
  Eigen::VectorXd b(4 * (num_joints - 1) + 2);
  for (int k = 1; k < num_joints; ++k) b.segment<4>(4 * (k - 1)) = quaternion_wxyz(joint_axis_angle(params, k));
  b[4 * (num_joints - 1)] = betas[0];
  b[4 * (num_joints - 1) + 1] = betas[1];
  return b;
}

void add_muscle_offsets(const MuscleDeformer& muscles, const VertexSelection& selection, const Eigen::VectorXd& feature,
                        Eigen::VectorXd& rest) {
  std::vector<int> needed;  // Decoder rows r (vertex vertex_lists[i][r]) the selection uses.
  // dv = D_i w over the nonzero entries of w only: M = A o W_m is sparse when a muscle reads a few
  // joints (the default horse's read ~3 of 37), and then most decoder columns are skipped.
  NonzeroEntries weights;
  Eigen::VectorXd dv;
  for (int i = 0; i < muscles.num_muscles(); ++i) {
    const std::vector<int>& list = muscles.vertex_lists[i];
    needed.clear();
    for (size_t r = 0; r < list.size(); ++r)
      if (selection.slot[list[r]] >= 0) needed.push_back(static_cast<int>(r));
    if (needed.empty()) continue;
    weights.assign(muscles.A.row(i).cwiseProduct(muscles.W_m.row(i)).transpose().cwiseProduct(feature));
    const Eigen::MatrixXd& decoder = muscles.decoders[i];
    // The decoder is column-major: one product over all its rows streams memory; a few
    // scattered rows are cheaper one by one.
    if (4 * needed.size() >= list.size()) {
      dv.setZero(decoder.rows());
      add_weighted_columns(decoder.data(), decoder.rows(), decoder.rows(), weights, dv.data());
      for (int r : needed) rest.segment<3>(3 * selection.slot[list[r]]) += dv.segment<3>(3 * r);
    } else {
      for (int r : needed)
        add_weighted_columns(decoder.data() + 3 * r, 3, decoder.rows(), weights,
                             rest.data() + 3 * selection.slot[list[r]]);
    }
  }
}

void visit_muscle_offset_derivatives(const MuscleDeformer& muscles, const VertexSelection& selection,
                                     const Params& params, int num_joints,
                                     const std::function<void(int, const CorrectiveRows&)>& visit) {
  const int J = num_joints;
  const int pose_features = 4 * (J - 1);
  const int pose_cols = 3 * (J - 1);
  // d b / d theta_k is the 4 x 3 quaternion derivative in rows 4 (k - 1) .. 4 (k - 1) + 3.
  std::vector<Eigen::Matrix<double, 4, 3>> dq(J);
  for (int k = 1; k < J; ++k) dq[k] = quaternion_wxyz_with_derivative(joint_axis_angle(params, k)).dq;
  std::vector<Eigen::Matrix<double, 4, 3>> scaled(J);
  std::vector<char> reads(J);  // Whether the muscle reads joint k's features (M_i nonzero there).

  // Decoder rows are processed in chunks of kChunk vertices so that the chunk's derivative
  // (3 kChunk x (3 (J - 1) + 2), column-major) stays in L1 while its rows are visited.
  constexpr int kChunk = 8;
  std::vector<int> needed;
  Eigen::MatrixXd gathered, derivative;
  for (int i = 0; i < muscles.num_muscles(); ++i) {
    const std::vector<int>& list = muscles.vertex_lists[i];
    needed.clear();
    for (size_t r = 0; r < list.size(); ++r)
      if (selection.slot[list[r]] >= 0) needed.push_back(static_cast<int>(r));
    if (needed.empty()) continue;
    // d dv / d b = D_i diag(M_i), and b depends on theta_k through 4 columns only.
    const Eigen::VectorXd m = muscles.A.row(i).cwiseProduct(muscles.W_m.row(i)).transpose();
    for (int k = 1; k < J; ++k) {
      reads[k] = (m.segment<4>(4 * (k - 1)).array() != 0.0).any();
      scaled[k] = m.segment<4>(4 * (k - 1)).asDiagonal() * dq[k];
    }
    const bool all_rows = 4 * needed.size() >= list.size();
    if (!all_rows) {
      gathered.resize(3 * needed.size(), muscles.num_features());
      for (size_t n = 0; n < needed.size(); ++n)
        gathered.middleRows<3>(3 * n) = muscles.decoders[i].middleRows<3>(3 * needed[n]);
    }
    const Eigen::MatrixXd& decoder = all_rows ? muscles.decoders[i] : gathered;
    const int rows_total = static_cast<int>(decoder.rows()) / 3;
    size_t next_needed = 0;
    for (int first = 0; first < rows_total; first += kChunk) {
      const int count = std::min(kChunk, rows_total - first);
      const auto block = decoder.middleRows(3 * first, 3 * count);
      derivative.resize(3 * count, pose_cols + 2);
      for (int k = 1; k < J; ++k) {
        if (reads[k])
          derivative.middleCols<3>(3 * (k - 1)).noalias() = block.middleCols<4>(4 * (k - 1)).lazyProduct(scaled[k]);
        else
          derivative.middleCols<3>(3 * (k - 1)).setZero();
      }
      derivative.col(pose_cols) = m[pose_features] * block.col(pose_features);
      derivative.col(pose_cols + 1) = m[pose_features + 1] * block.col(pose_features + 1);
      for (; next_needed < needed.size(); ++next_needed) {
        const int r = all_rows ? needed[next_needed] : static_cast<int>(next_needed);
        if (r >= first + count) break;
        visit(selection.slot[list[needed[next_needed]]],
              CorrectiveRows{derivative.data() + 3 * (r - first), 1, derivative.rows()});
      }
    }
  }
}

}  // namespace varen::model::detail

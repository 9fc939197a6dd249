// Forward evaluation with the exact Jacobian of vertices and joints.
//
// A posed vertex is v = R_b u + t_b with R_b = sum_j w_j world_R_j, t_b = sum_j w_j skin_t_j and
// u = v_shaped + correctives. Rotating joint k by d theta_k turns everything attached below it
// about its posed position p_k with the world axis Omega_k d theta_k, Omega_k = world_R_parent(k)
// times the spatial Jacobian of theta_k. So, with y_k = sum over weighted joints j below k of
// w_j (world_R_j u + skin_t_j) and W_k the sum of those weights,
//   dv/dtheta_k = -[y_k - W_k p_k]_x Omega_k + R_b du/dtheta_k,
//   dv/dbetas   = R_b (du/dbetas) + sum_j w_j d skin_t_j / dbetas.
#include <algorithm>
#include <optional>

#include "evaluation.h"
#include "weighted_columns.h"
#include "varen/model/rotation.h"

namespace varen::model {
namespace {

using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using RowMatrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;

// Derivatives of the chain with respect to the betas (through the rest joints) and the world axes.
struct ChainDerivatives {
  std::vector<Eigen::Matrix3d> world_axes;  // Omega_k: column a is the world axis of d theta_k[a].
  std::vector<Matrix3Xd> d_world_t;         // d world_t_j / d betas, 3 x B; empty without betas columns.
  std::vector<RowMatrix3Xd> d_skin_t;       // d skin_t_j / d betas, 3 x B; empty without betas columns.
};

ChainDerivatives chain_derivatives(const BodyModel& model, const Params& params, const detail::Kinematics& kinematics,
                                   bool betas_columns) {
  const int J = model.num_joints();
  ChainDerivatives d;
  d.world_axes.resize(J);
  for (int j = 0; j < J; ++j) {
    const int parent = model.parents[j];
    const Eigen::Matrix3d spatial = rotation_spatial_jacobian(detail::joint_axis_angle(params, j));
    d.world_axes[j] = parent < 0 ? spatial : Eigen::Matrix3d(kinematics.world_R[parent] * spatial);
  }
  if (!betas_columns) return d;
  const RowMatrixXd joint_shapedirs = detail::regress_joint_shapedirs(model);
  d.d_world_t.resize(J);
  d.d_skin_t.resize(J);
  for (int j = 0; j < J; ++j) {
    const int parent = model.parents[j];
    const auto d_rest = joint_shapedirs.middleRows<3>(3 * j);
    if (parent < 0)
      d.d_world_t[j] = d_rest;
    else
      d.d_world_t[j] =
          d.d_world_t[parent] + kinematics.world_R[parent] * (d_rest - joint_shapedirs.middleRows<3>(3 * parent));
    d.d_skin_t[j] = d.d_world_t[j] - kinematics.world_R[j] * d_rest;
  }
  return d;
}

void fill_joint_jacobian(const BodyModel& model, const detail::Kinematics& kinematics, const ChainDerivatives& d,
                         const ParameterLayout& layout, RowMatrixXd& out) {
  const int J = model.num_joints();
  out.setZero(3 * J, layout.size());
  for (int j = 0; j < J; ++j) {
    auto rows = out.middleRows<3>(3 * j);
    rows.middleCols<3>(layout.transl()).setIdentity();
    if (layout.num_betas > 0) rows.middleCols(layout.betas(), layout.num_betas) = d.d_world_t[j];
    for (int k = model.parents[j]; k >= 0; k = model.parents[k])
      rows.middleCols<3>(layout.rotation(k)).noalias() =
          -skew(kinematics.world_t[j] - kinematics.world_t[k]) * d.world_axes[k];
  }
}

// The skinning chain rule, written into the rows of `jacobian` (3U x P) in two passes that each
// write their columns exactly once: pose_columns() (rotations and transl) per vertex in any
// order, so muscle vertices can be done while their decoder rows are in cache, then
// beta_columns() over all vertices in ascending order, reading shapedirs tile by tile.
class SkinningChain {
 public:
  SkinningChain(const BodyModel& model, const detail::VertexSelection& selection, const detail::Kinematics& kinematics,
                const ChainDerivatives& d, const Eigen::VectorXd& rest, const ParameterLayout& layout,
                RowMatrixXd& jacobian)
      : model_(model),
        selection_(selection),
        kinematics_(kinematics),
        d_(d),
        rest_(rest),
        layout_(layout),
        jacobian_(jacobian),
        J_(model.num_joints()),
        P_(layout.size()),
        blend_(selection.ids.size()),
        beta_correctives_(selection.ids.size(), Eigen::Matrix<double, 3, 2>::Zero()),
        below_(J_, Eigen::Vector3d::Zero()),
        weight_below_(J_, 0.0),
        is_touched_(J_, 0) {
    touched_.reserve(J_);
    for (size_t u = 0; u < selection.ids.size(); ++u) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (SparseRowMatrix::InnerIterator it(model.lbs_weights, selection.ids[u]); it; ++it)
        R += it.value() * kinematics.world_R[it.col()];
      blend_[u] = R;
    }
  }

  // Rotation and transl columns of vertex u. `corrective` is du/dparams of its correctives
  // (nullptr: none); with `beta_corrective` its last two columns are du/dbetas[0..1].
  void pose_columns(int u, const detail::CorrectiveRows* corrective, bool beta_corrective) {
    const Eigen::Matrix3d& R = blend_[u];
    const Eigen::Vector3d x = rest_.segment<3>(3 * u);
    for (SparseRowMatrix::InnerIterator it(model_.lbs_weights, selection_.ids[u]); it; ++it) {
      const int j = static_cast<int>(it.col());
      const double w = it.value();
      const Eigen::Vector3d posed = kinematics_.world_R[j] * x + kinematics_.skin_t[j];
      for (int k = j; k >= 0; k = model_.parents[k]) {
        below_[k] += w * posed;
        weight_below_[k] += w;
        if (!is_touched_[k]) is_touched_[k] = 1, touched_.push_back(k);
      }
    }
    double* out[3];
    for (int c = 0; c < 3; ++c) out[c] = jacobian_.data() + (3 * static_cast<Eigen::Index>(u) + c) * P_;
    const int pose_begin = layout_.rotation(1), pose_cols = 3 * (J_ - 1);
    if (corrective) {
      // Read all three rows of a column before writing: `corrective` may alias the output rows.
      const detail::CorrectiveRows& du = *corrective;
      for (int col = 0; col < pose_cols; ++col) {
        const double a = du(0, col), b = du(1, col), e = du(2, col);
        for (int c = 0; c < 3; ++c) out[c][pose_begin + col] = R(c, 0) * a + R(c, 1) * b + R(c, 2) * e;
      }
      if (beta_corrective)
        for (int c = 0; c < 3; ++c)
          for (int col = 0; col < 2; ++col) beta_correctives_[u](c, col) = du(c, pose_cols + col);
    } else {
      for (int c = 0; c < 3; ++c) std::fill(out[c] + pose_begin, out[c] + pose_begin + pose_cols, 0.0);
    }
    for (int c = 0; c < 3; ++c) {
      std::fill(out[c], out[c] + pose_begin, 0.0);
      for (int a = 0; a < 3; ++a) out[c][layout_.transl() + a] = a == c ? 1.0 : 0.0;
    }
    for (int k : touched_) {
      const Eigen::Matrix3d block = -skew(below_[k] - weight_below_[k] * kinematics_.world_t[k]) * d_.world_axes[k];
      for (int c = 0; c < 3; ++c)
        for (int a = 0; a < 3; ++a) out[c][layout_.rotation(k) + a] += block(c, a);
      below_[k].setZero();
      weight_below_[k] = 0.0;
      is_touched_[k] = 0;
    }
    touched_.clear();
  }

  // Betas columns of every vertex: R (shapedirs rows + du/dbetas of the correctives) + sum_j w_j d skin_t_j.
  void beta_columns(const Eigen::Ref<const Eigen::MatrixXd>& shapedir_rows) {
    const int B = layout_.num_betas;
    const size_t U = selection_.ids.size();
    // shapedir_rows is column-major: copy it tile by tile with contiguous column reads, so the
    // per-vertex rows come from a small row-major tile instead of B scattered pages.
    constexpr int kTile = 32;
    RowMatrixXd tile(3 * kTile, B);
    RowMatrix3Xd shape(3, B);
    for (size_t u = 0; u < U; ++u) {
      if (u % kTile == 0) {
        const Eigen::Index rows = 3 * std::min<Eigen::Index>(kTile, U - u);
        for (int b = 0; b < B; ++b) {
          const double* column = shapedir_rows.col(b).data() + 3 * u;
          for (Eigen::Index r = 0; r < rows; ++r) tile(r, b) = column[r];
        }
      }
      const int t = 3 * static_cast<int>(u % kTile);
      tile.block(t, 0, 3, std::min(2, B)) += beta_correctives_[u].leftCols(std::min(2, B));
      shape.setZero();
      for (SparseRowMatrix::InnerIterator it(model_.lbs_weights, selection_.ids[u]); it; ++it)
        shape.noalias() += it.value() * d_.d_skin_t[it.col()];
      const Eigen::Matrix3d& R = blend_[u];
      for (int c = 0; c < 3; ++c) {
        Eigen::Map<Eigen::RowVectorXd> row(
            jacobian_.data() + (3 * static_cast<Eigen::Index>(u) + c) * P_ + layout_.betas(), B);
        row = R(c, 0) * tile.row(t) + R(c, 1) * tile.row(t + 1) + R(c, 2) * tile.row(t + 2) + shape.row(c);
      }
    }
  }

 private:
  const BodyModel& model_;
  const detail::VertexSelection& selection_;
  const detail::Kinematics& kinematics_;
  const ChainDerivatives& d_;
  const Eigen::VectorXd& rest_;
  const ParameterLayout& layout_;
  RowMatrixXd& jacobian_;
  const int J_;
  const Eigen::Index P_;
  std::vector<Eigen::Matrix3d> blend_;                         // R_b of each distinct vertex.
  std::vector<Eigen::Matrix<double, 3, 2>> beta_correctives_;  // du/dbetas[0..1] of the correctives.
  // Per-joint sums y_k, W_k of the current vertex; `touched_` lists the joints to visit and reset.
  std::vector<Eigen::Vector3d> below_;
  std::vector<double> weight_below_;
  std::vector<char> is_touched_;
  std::vector<int> touched_;
};

}  // namespace

ModelOutput evaluate_with_jacobian(const BodyModel& model, const Params& params, const EvaluateOptions& options,
                                   ModelJacobian& jacobian) {
  const Eigen::VectorXd betas = detail::checked_betas(model, params);
  const PoseCorrectives correctives = resolve_correctives(model, options.correctives);
  const detail::VertexSelection selection = detail::select_vertices(model, options);
  const ShapedRest* shaped = detail::checked_shaped_rest(model, options, betas);
  const bool betas_columns = options.betas_jacobian && model.num_betas() > 0;
  const ParameterLayout layout{model.num_joints(), betas_columns ? model.num_betas() : 0};
  const Eigen::Index U = static_cast<Eigen::Index>(selection.ids.size());

  const Eigen::MatrixX3d rest_joints = shaped ? shaped->joints : detail::regress_joints(model, betas);
  const detail::Kinematics kinematics = detail::pose_chain(model, params, rest_joints);
  const ChainDerivatives chain = chain_derivatives(model, params, kinematics, betas_columns);

  // Without duplicate rows the Jacobian is built in place; otherwise per distinct vertex, then copied out.
  RowMatrixXd distinct;
  RowMatrixXd& rest_jacobian = selection.output_rows.empty() ? jacobian.vertices : distinct;
  rest_jacobian.resize(3 * U, layout.size());  // Every entry is written below; no clearing pass.

  // The shapedirs rows are read for the betas columns, and for the rest shape when none is given.
  std::optional<detail::VertexRows> shapedir_rows;
  if (betas_columns || !shaped) shapedir_rows.emplace(model.shapedirs, selection);
  Eigen::VectorXd rest = shaped ? detail::selected_rest_vertices(*shaped, selection)
                                : detail::shaped_vertices(model, selection, shapedir_rows->get(), betas);
  if (correctives == PoseCorrectives::Muscles)
    detail::add_muscle_offsets(*model.muscles, selection, detail::muscle_feature(params, betas, model.num_joints()),
                               rest);
  std::optional<detail::VertexRows> posedir_rows;
  if (correctives == PoseCorrectives::PoseBlendShapes) {
    posedir_rows.emplace(model.posedirs, selection);
    detail::add_matrix_vector_product(posedir_rows->get(), detail::pose_feature(kinematics), rest);
  }

  SkinningChain skinning(model, selection, kinematics, chain, rest, layout, rest_jacobian);
  if (correctives == PoseCorrectives::PoseBlendShapes) {
    // The blend shape derivatives are written into the output rows first and chained in place.
    detail::set_pose_blend_shape_derivatives(params, posedir_rows->get(), layout, rest_jacobian);
    for (Eigen::Index u = 0; u < U; ++u) {
      const detail::CorrectiveRows du{rest_jacobian.data() + 3 * u * layout.size() + layout.rotation(1), layout.size(),
                                      1};
      skinning.pose_columns(static_cast<int>(u), &du, false);
    }
  } else {
    std::vector<char> done(U, 0);
    if (correctives == PoseCorrectives::Muscles) {
      detail::visit_muscle_offset_derivatives(*model.muscles, selection, params, model.num_joints(),
                                              [&](int u, const detail::CorrectiveRows& du) {
                                                skinning.pose_columns(u, &du, true);
                                                done[u] = 1;
                                              });
    }
    for (Eigen::Index u = 0; u < U; ++u)
      if (!done[u]) skinning.pose_columns(static_cast<int>(u), nullptr, false);
  }
  if (betas_columns) skinning.beta_columns(shapedir_rows->get());

  if (!selection.output_rows.empty()) {
    jacobian.vertices.resize(3 * static_cast<Eigen::Index>(selection.output_rows.size()), layout.size());
    for (size_t r = 0; r < selection.output_rows.size(); ++r)
      jacobian.vertices.middleRows<3>(3 * r) = distinct.middleRows<3>(3 * selection.output_rows[r]);
  }
  jacobian.layout = layout;
  fill_joint_jacobian(model, kinematics, chain, layout, jacobian.joints);

  ModelOutput output;
  output.vertices = detail::skin(model, selection, kinematics, rest);
  detail::fill_skeleton_output(kinematics, rest_joints, correctives, output);
  return output;
}

}  // namespace varen::model

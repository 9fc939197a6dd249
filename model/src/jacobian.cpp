// Forward evaluation with the exact Jacobian of vertices and joints.
//
// A posed vertex is v = R_b u + t_b with R_b = sum_j w_j world_R_j, t_b = sum_j w_j skin_t_j and
// u = v_shaped + correctives. Rotating joint k by d theta_k turns everything attached below it
// about its posed position p_k with the world axis Omega_k d theta_k, Omega_k = world_R_parent(k)
// times the spatial Jacobian of theta_k. So, with y_k = sum over weighted joints j below k of
// w_j (world_R_j u + skin_t_j) and W_k the sum of those weights,
//   dv/dtheta_k = -[y_k - W_k p_k]_x Omega_k + R_b du/dtheta_k,
//   dv/dbetas   = R_b (du/dbetas) + sum_j w_j d skin_t_j / dbetas.
#include <Eigen/Geometry>

#include "evaluation.h"
#include "varen/model/rotation.h"

namespace varen::model {
namespace {

using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;

// Derivatives of the chain with respect to the betas (through the rest joints) and the world axes.
struct ChainDerivatives {
  std::vector<Eigen::Matrix3d> world_axes;  // Omega_k: column a is the world axis of d theta_k[a].
  std::vector<Matrix3Xd> d_world_t;          // d world_t_j / d betas, 3 x B.
  std::vector<Matrix3Xd> d_skin_t;           // d skin_t_j / d betas, 3 x B.
};

ChainDerivatives chain_derivatives(const BodyModel& model, const Params& params, const detail::Kinematics& kinematics) {
  const int J = model.num_joints();
  const RowMatrixXd joint_shapedirs = detail::regress_joint_shapedirs(model);
  ChainDerivatives d;
  d.world_axes.resize(J);
  d.d_world_t.resize(J);
  d.d_skin_t.resize(J);
  for (int j = 0; j < J; ++j) {
    const int parent = model.parents[j];
    const Eigen::Matrix3d spatial = rotation_spatial_jacobian(detail::joint_axis_angle(params, j));
    const auto d_rest = joint_shapedirs.middleRows<3>(3 * j);
    if (parent < 0) {
      d.world_axes[j] = spatial;
      d.d_world_t[j] = d_rest;
    } else {
      d.world_axes[j] = kinematics.world_R[parent] * spatial;
      d.d_world_t[j] = d.d_world_t[parent] + kinematics.world_R[parent] * (d_rest - joint_shapedirs.middleRows<3>(3 * parent));
    }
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
    rows.middleCols(layout.betas(), layout.num_betas) = d.d_world_t[j];
    for (int k = model.parents[j]; k >= 0; k = model.parents[k])
      rows.middleCols<3>(layout.rotation(k)).noalias() = -skew(kinematics.world_t[j] - kinematics.world_t[k]) * d.world_axes[k];
  }
}

// Turns rows of `rest_jacobian` holding du/dparams (correctives only) into dv/dparams.
void chain_through_skinning(const BodyModel& model, const detail::VertexSelection& selection,
                            const detail::Kinematics& kinematics, const ChainDerivatives& d,
                            const Eigen::Ref<const Eigen::MatrixXd>& shapedir_rows, const Eigen::VectorXd& rest,
                            bool has_correctives, const ParameterLayout& layout, RowMatrixXd& jacobian) {
  const int J = model.num_joints();
  const int B = layout.num_betas;
  const int pose_cols = 3 * (J - 1);
  // Per-joint sums y_k, W_k of the current vertex; `touched` lists the joints to visit and reset.
  std::vector<Eigen::Vector3d> below(J, Eigen::Vector3d::Zero());
  std::vector<double> weight_below(J, 0.0);
  std::vector<char> is_touched(J, 0);
  std::vector<int> touched;
  touched.reserve(J);
  Matrix3Xd corrective_pose(3, pose_cols);
  Matrix3Xd shape(3, B);
  Matrix3Xd du_dbetas(3, B);

  for (size_t u = 0; u < selection.ids.size(); ++u) {
    const int v = selection.ids[u];
    const Eigen::Vector3d x = rest.segment<3>(3 * u);
    Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
    shape.setZero();
    for (SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it) {
      const int j = static_cast<int>(it.col());
      const double w = it.value();
      R += w * kinematics.world_R[j];
      shape.noalias() += w * d.d_skin_t[j];
      const Eigen::Vector3d posed = kinematics.world_R[j] * x + kinematics.skin_t[j];
      for (int k = j; k >= 0; k = model.parents[k]) {
        below[k] += w * posed;
        weight_below[k] += w;
        if (!is_touched[k]) is_touched[k] = 1, touched.push_back(k);
      }
    }

    auto rows = jacobian.middleRows<3>(3 * u);
    if (has_correctives) {
      corrective_pose = rows.middleCols(layout.rotation(1), pose_cols);
      rows.middleCols(layout.rotation(1), pose_cols).noalias() = R * corrective_pose;
    }
    du_dbetas = shapedir_rows.middleRows<3>(3 * u);
    du_dbetas.leftCols(std::min(2, B)) += rows.middleCols(layout.betas(), std::min(2, B));
    rows.middleCols(layout.betas(), B).noalias() = R * du_dbetas + shape;
    rows.middleCols<3>(layout.transl()).setIdentity();
    for (int k : touched) {
      rows.middleCols<3>(layout.rotation(k)).noalias() -=
          skew(below[k] - weight_below[k] * kinematics.world_t[k]) * d.world_axes[k];
      below[k].setZero();
      weight_below[k] = 0.0;
      is_touched[k] = 0;
    }
    touched.clear();
  }
}

}  // namespace

ModelOutput evaluate_with_jacobian(const BodyModel& model, const Params& params, const EvaluateOptions& options,
                                   ModelJacobian& jacobian) {
  const Eigen::VectorXd betas = detail::checked_betas(model, params);
  const PoseCorrectives correctives = resolve_correctives(model, options.correctives);
  const detail::VertexSelection selection = detail::select_vertices(model, options);
  const ParameterLayout layout = ParameterLayout::of(model);
  const Eigen::Index U = static_cast<Eigen::Index>(selection.ids.size());

  const Eigen::MatrixX3d rest_joints = detail::regress_joints(model, betas);
  const detail::Kinematics kinematics = detail::pose_chain(model, params, rest_joints);
  const ChainDerivatives chain = chain_derivatives(model, params, kinematics);

  // Without duplicate rows the Jacobian is built in place; otherwise per distinct vertex, then copied out.
  RowMatrixXd distinct;
  RowMatrixXd& rest_jacobian = selection.output_rows.empty() ? jacobian.vertices : distinct;
  rest_jacobian.setZero(3 * U, layout.size());

  const detail::VertexRows shapedir_rows(model.shapedirs, selection);
  Eigen::VectorXd rest = detail::shaped_vertices(model, selection, shapedir_rows.get(), betas);
  if (correctives == PoseCorrectives::PoseBlendShapes) {
    const detail::VertexRows posedir_rows(model.posedirs, selection);
    rest.noalias() += posedir_rows.get() * detail::pose_feature(kinematics);
    detail::set_pose_blend_shape_derivatives(params, posedir_rows.get(), layout, rest_jacobian);
  } else if (correctives == PoseCorrectives::Muscles) {
    detail::add_muscle_offsets(*model.muscles, selection, detail::muscle_feature(params, betas, model.num_joints()), rest);
    detail::add_muscle_offset_derivatives(*model.muscles, selection, params, layout, rest_jacobian);
  }
  chain_through_skinning(model, selection, kinematics, chain, shapedir_rows.get(), rest,
                         correctives != PoseCorrectives::None, layout, rest_jacobian);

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

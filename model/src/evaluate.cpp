// Forward evaluation: shape, pose correctives, kinematic chain, linear blend skinning.
#include "varen/model/evaluate.h"

#include <string>

#include "evaluation.h"
#include "weighted_columns.h"
#include "varen/model/error.h"

namespace varen::model {
namespace detail {

VertexSelection select_vertices(const BodyModel& model, const EvaluateOptions& options) {
  const int count = vertex_count(model, options.resolution);
  VertexSelection selection;
  selection.slot.assign(model.num_vertices(), -1);
  if (options.vertex_subset.empty()) {
    selection.ids.resize(count);
    for (int v = 0; v < count; ++v) selection.ids[v] = selection.slot[v] = v;
    return selection;
  }
  selection.output_rows.reserve(options.vertex_subset.size());
  for (int v : options.vertex_subset) {
    if (v < 0 || v >= count)
      throw Error("evaluate: vertex_subset holds vertex " + std::to_string(v) + ", outside [0, " +
                  std::to_string(count) + ") of the " + (options.resolution == Resolution::Low ? "low" : "full") +
                  "-resolution mesh of model '" + model.name + "'");
    if (selection.slot[v] < 0) {
      selection.slot[v] = static_cast<int>(selection.ids.size());
      selection.ids.push_back(v);
    }
    selection.output_rows.push_back(selection.slot[v]);
  }
  selection.is_prefix = false;
  for (size_t r = 0; r < selection.ids.size(); ++r) {
    if (selection.ids[r] != static_cast<int>(r)) return selection;
  }
  if (selection.ids.size() == selection.output_rows.size()) {
    selection.is_prefix = true;
    selection.output_rows.clear();
  }
  return selection;
}

Eigen::VectorXd checked_betas(const BodyModel& model, const Params& params) {
  const int J = model.num_joints();
  const int B = model.num_betas();
  if (params.body_pose.rows() != J - 1)
    throw Error("params: body_pose has " + std::to_string(params.body_pose.rows()) + " rows, model '" + model.name +
                "' expects " + std::to_string(J - 1) + " (one axis-angle per non-root joint)");
  if (params.betas.size() > B)
    throw Error("params: betas has " + std::to_string(params.betas.size()) + " entries, model '" + model.name +
                "' has " + std::to_string(B));
  if (!params.global_orient.allFinite()) throw Error("params: global_orient is not finite");
  if (!params.transl.allFinite()) throw Error("params: transl is not finite");
  if (!params.body_pose.allFinite()) throw Error("params: body_pose is not finite");
  if (!params.betas.allFinite()) throw Error("params: betas is not finite");
  Eigen::VectorXd betas = Eigen::VectorXd::Zero(B);
  betas.head(params.betas.size()) = params.betas;
  return betas;
}

namespace {

Eigen::MatrixXd gather_vertex_rows(const Eigen::MatrixXd& matrix, const VertexSelection& selection) {
  if (selection.is_prefix) return {};
  Eigen::MatrixXd out(3 * selection.ids.size(), matrix.cols());
  for (size_t u = 0; u < selection.ids.size(); ++u)
    out.middleRows<3>(3 * u) = matrix.middleRows<3>(3 * selection.ids[u]);
  return out;
}

}  // namespace

VertexRows::VertexRows(const Eigen::MatrixXd& matrix, const VertexSelection& selection)
    : gathered_(gather_vertex_rows(matrix, selection)),
      view_(selection.is_prefix ? Eigen::Ref<const Eigen::MatrixXd>(matrix.topRows(3 * selection.ids.size()))
                                : Eigen::Ref<const Eigen::MatrixXd>(gathered_)) {}

Eigen::VectorXd shaped_vertices(const BodyModel& model, const VertexSelection& selection,
                                const Eigen::Ref<const Eigen::MatrixXd>& shapedir_rows, const Eigen::VectorXd& betas) {
  Eigen::VectorXd rest = Eigen::VectorXd::Zero(shapedir_rows.rows());
  add_matrix_vector_product(shapedir_rows, betas, rest);
  for (size_t u = 0; u < selection.ids.size(); ++u)
    rest.segment<3>(3 * u) += model.v_template.row(selection.ids[u]).transpose();
  if (model.personal_shape.rows() > 0)
    for (size_t u = 0; u < selection.ids.size(); ++u)
      rest.segment<3>(3 * u) += model.personal_shape.row(selection.ids[u]).transpose();
  return rest;
}

Eigen::MatrixX3d skin(const BodyModel& model, const VertexSelection& selection, const Kinematics& kinematics,
                      const Eigen::VectorXd& rest) {
  const size_t U = selection.ids.size();
  Eigen::MatrixX3d vertices(U, 3);
  for (size_t u = 0; u < U; ++u) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (SparseRowMatrix::InnerIterator it(model.lbs_weights, selection.ids[u]); it; ++it) {
      R += it.value() * kinematics.world_R[it.col()];
      t += it.value() * kinematics.skin_t[it.col()];
    }
    vertices.row(u) = (R * rest.segment<3>(3 * u) + t).transpose();
  }
  if (selection.output_rows.empty()) return vertices;
  Eigen::MatrixX3d rows(selection.output_rows.size(), 3);
  for (size_t r = 0; r < selection.output_rows.size(); ++r) rows.row(r) = vertices.row(selection.output_rows[r]);
  return rows;
}

void fill_skeleton_output(const Kinematics& kinematics, const Eigen::MatrixX3d& rest_joints,
                          PoseCorrectives correctives, ModelOutput& output) {
  const int J = static_cast<int>(kinematics.world_R.size());
  output.joints.resize(J, 3);
  output.joint_transforms.assign(J, Eigen::Matrix4d::Identity());
  for (int j = 0; j < J; ++j) {
    output.joints.row(j) = kinematics.world_t[j].transpose();
    output.joint_transforms[j].topLeftCorner<3, 3>() = kinematics.world_R[j];
    output.joint_transforms[j].topRightCorner<3, 1>() = kinematics.world_t[j];
  }
  output.rest_joints = rest_joints;
  output.correctives = correctives;
}

}  // namespace detail

int vertex_count(const BodyModel& model, Resolution resolution) {
  return resolution == Resolution::Low ? model.low_res_vertex_count : model.num_vertices();
}

const Eigen::MatrixX3i& faces_of(const BodyModel& model, Resolution resolution) {
  if (resolution == Resolution::Full || model.low_res_vertex_count == model.num_vertices()) return model.faces;
  if (model.faces_low.rows() == 0)
    throw Error("model '" + model.name + "' has a low-resolution vertex prefix but no low-resolution faces (f_low)");
  return model.faces_low;
}

PoseCorrectives resolve_correctives(const BodyModel& model, PoseCorrectives requested) {
  switch (requested) {
    case PoseCorrectives::Auto:
      if (model.has_muscles()) return PoseCorrectives::Muscles;
      return model.has_pose_blend_shapes() ? PoseCorrectives::PoseBlendShapes : PoseCorrectives::None;
    case PoseCorrectives::Muscles:
      if (!model.has_muscles()) throw Error("model '" + model.name + "' has no muscle deformer");
      return requested;
    case PoseCorrectives::PoseBlendShapes:
      if (!model.has_pose_blend_shapes()) throw Error("model '" + model.name + "' has no pose blend shapes (posedirs)");
      return requested;
    case PoseCorrectives::None:
      break;
  }
  return PoseCorrectives::None;
}

ModelOutput evaluate(const BodyModel& model, const Params& params, const EvaluateOptions& options) {
  const Eigen::VectorXd betas = detail::checked_betas(model, params);
  const PoseCorrectives correctives = resolve_correctives(model, options.correctives);
  const detail::VertexSelection selection = detail::select_vertices(model, options);

  const ShapedRest* shaped = detail::checked_shaped_rest(model, options, betas);

  const Eigen::MatrixX3d rest_joints = shaped ? shaped->joints : detail::regress_joints(model, betas);
  const detail::Kinematics kinematics = detail::pose_chain(model, params, rest_joints);

  Eigen::VectorXd rest;
  if (shaped) {
    rest = detail::selected_rest_vertices(*shaped, selection);
  } else {
    const detail::VertexRows shapedir_rows(model.shapedirs, selection);
    rest = detail::shaped_vertices(model, selection, shapedir_rows.get(), betas);
  }
  if (correctives == PoseCorrectives::PoseBlendShapes) {
    const detail::VertexRows posedir_rows(model.posedirs, selection);
    detail::add_matrix_vector_product(posedir_rows.get(), detail::pose_feature(kinematics), rest);
  } else if (correctives == PoseCorrectives::Muscles) {
    detail::add_muscle_offsets(*model.muscles, selection, detail::muscle_feature(params, betas, model.num_joints()),
                               rest);
  }

  ModelOutput output;
  output.vertices = detail::skin(model, selection, kinematics, rest);
  detail::fill_skeleton_output(kinematics, rest_joints, correctives, output);
  return output;
}

}  // namespace varen::model

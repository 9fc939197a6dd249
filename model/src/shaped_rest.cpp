#include "varen/model/shaped_rest.h"

#include <string>

#include "evaluation.h"
#include "varen/model/error.h"

namespace varen::model {

ShapedRest shaped_rest(const BodyModel& model, const Eigen::VectorXd& betas) {
  const int B = model.num_betas();
  if (betas.size() > B)
    throw Error("shaped_rest: betas has " + std::to_string(betas.size()) + " entries, model '" + model.name + "' has " +
                std::to_string(B));
  if (!betas.allFinite()) throw Error("shaped_rest: betas is not finite");
  ShapedRest shaped;
  shaped.betas = Eigen::VectorXd::Zero(B);
  shaped.betas.head(betas.size()) = betas;
  const detail::VertexSelection all = detail::select_vertices(model, EvaluateOptions{});
  const detail::VertexRows shapedir_rows(model.shapedirs, all);
  const Eigen::VectorXd rest = detail::shaped_vertices(model, all, shapedir_rows.get(), shaped.betas);
  shaped.vertices =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(rest.data(), model.num_vertices(), 3);
  shaped.joints = detail::regress_joints(model, shaped.betas);
  return shaped;
}

namespace detail {

const ShapedRest* checked_shaped_rest(const BodyModel& model, const EvaluateOptions& options,
                                      const Eigen::VectorXd& betas) {
  const ShapedRest* shaped = options.shaped_rest;
  if (!shaped) return nullptr;
  if (shaped->vertices.rows() != model.num_vertices() || shaped->joints.rows() != model.num_joints() ||
      shaped->betas.size() != betas.size())
    throw Error("evaluate: EvaluateOptions::shaped_rest has " + std::to_string(shaped->vertices.rows()) +
                " vertices, " + std::to_string(shaped->joints.rows()) + " joints and " +
                std::to_string(shaped->betas.size()) + " betas; model '" + model.name + "' has " +
                std::to_string(model.num_vertices()) + ", " + std::to_string(model.num_joints()) + " and " +
                std::to_string(betas.size()));
  // == rather than bitwise: -0.0 and 0.0 shape the horse alike.
  if (!(shaped->betas.array() == betas.array()).all())
    throw Error("evaluate: EvaluateOptions::shaped_rest was computed for other betas than the params' (model '" +
                model.name + "')");
  return shaped;
}

Eigen::VectorXd selected_rest_vertices(const ShapedRest& shaped, const VertexSelection& selection) {
  Eigen::VectorXd rest(3 * static_cast<Eigen::Index>(selection.ids.size()));
  for (size_t u = 0; u < selection.ids.size(); ++u)
    rest.segment<3>(3 * static_cast<Eigen::Index>(u)) = shaped.vertices.row(selection.ids[u]).transpose();
  return rest;
}

}  // namespace detail
}  // namespace varen::model

#include "varen/registration/model_point_cost.h"

#include <algorithm>
#include <unordered_map>

#include "varen/model/error.h"
#include "varen/registration/parameter_blocks.h"

namespace varen::registration {

PointTarget PointTarget::vertex(int id, const Eigen::Vector3d& target, double scale) {
  PointTarget t;
  t.corners = Eigen::Vector3i::Constant(id);
  t.target = target;
  t.scale = scale;
  return t;
}

ModelPointCost::ModelPointCost(const model::BodyModel& model, std::vector<PointTarget> targets,
                               const model::EvaluateOptions& options)
    : model_(model), targets_(std::move(targets)), options_(options) {
  if (targets_.empty()) throw Error("ModelPointCost: no targets");
  std::vector<int> ids;
  for (const PointTarget& t : targets_)
    for (int k = 0; k < 3; ++k) ids.push_back(t.corners[k]);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::unordered_map<int, int> row_of;
  for (size_t r = 0; r < ids.size(); ++r) row_of[ids[r]] = static_cast<int>(r);
  for (const PointTarget& t : targets_)
    local_corners_.emplace_back(row_of[t.corners[0]], row_of[t.corners[1]], row_of[t.corners[2]]);
  options_.vertex_subset = std::move(ids);

  const ParameterBlocks probe(model, model::Params::zero(model));
  for (int size : probe.block_sizes()) mutable_parameter_block_sizes()->push_back(size);
  set_num_residuals(static_cast<int>(3 * targets_.size()));
}

bool ModelPointCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int J = model_.num_joints(), B = model_.num_betas();
  const model::Params params = ParameterBlocks::params_from(parameters, J, B);
  const int num_blocks = static_cast<int>(parameter_block_sizes().size());
  bool any_jacobian = false;
  for (int b = 0; jacobians && b < num_blocks; ++b) any_jacobian |= jacobians[b] != nullptr;

  model::ModelOutput output;
  if (any_jacobian)
    output = model::evaluate_with_jacobian(model_, params, options_, jacobian_);
  else
    output = model::evaluate(model_, params, options_);

  const model::ParameterLayout layout = model::ParameterLayout::of(model_);
  for (size_t t = 0; t < targets_.size(); ++t) {
    const PointTarget& target = targets_[t];
    const Eigen::Vector3i& rows = local_corners_[t];
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) point += target.barycentric[k] * output.vertices.row(rows[k]).transpose();
    const Eigen::Matrix3d weighted = target.scale * target.projection;
    Eigen::Map<Eigen::Vector3d>(residuals + 3 * t) = weighted * (point - target.target);
    if (!any_jacobian) continue;
    for (int b = 0; b < num_blocks; ++b) {
      if (!jacobians[b]) continue;
      const int size = parameter_block_sizes()[static_cast<size_t>(b)];
      const int column = ParameterBlocks::layout_column(b, layout);
      Eigen::Matrix<double, 3, Eigen::Dynamic> d = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, size);
      for (int k = 0; k < 3; ++k)
        if (target.barycentric[k] != 0.0) d += target.barycentric[k] * jacobian_.vertex_block(rows[k], column, size);
      Eigen::Map<model::RowMatrixXd>(jacobians[b] + 3 * t * static_cast<size_t>(size), 3, size) = weighted * d;
    }
  }
  return true;
}

}  // namespace varen::registration

#pragma once
// The data terms of a fit as Ceres cost functions: every residual is a weighted difference
// between a point of the posed model (a barycentric blend of up to three vertices) and a fixed
// target point, point-to-point (3 residuals) or along a unit normal (point-to-plane, 1 residual).
// One Evaluate call poses the model once (model::evaluate_with_jacobian on the vertices its
// targets use) for all its residuals, which is far cheaper than one model evaluation per residual.
//
// Residuals of target t, with p_t = sum_k w_tk * v(corner_tk) (v the posed vertices, metres):
//   point-to-point:  r_t = s_t * (p_t - target_t)                (3 numbers)
//   point-to-plane:  r_t = s_t * n_t^T (p_t - target_t)          (1 number)
// The point-to-plane residual's square equals that of the projection s_t n_t n_t^T (p_t - target_t).
// Parameter blocks: ParameterBlocks' order, all of them or a listed subset (group_point_targets).

#include <ceres/cost_function.h>

#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/registration/parameter_blocks.h"
#include "varen/registration/point_targets.h"

namespace varen::registration {

class ModelPointCost : public ceres::CostFunction {
 public:
  // A cost over every parameter block. `model` must outlive the cost, and so must
  // `options.shaped_rest` when given. `options.vertex_subset` is ignored: the targets decide it;
  // so is `options.betas_jacobian`: each call computes the betas columns only when Ceres asks. Throws varen::Error when
  // `targets` is empty.
  ModelPointCost(const model::BodyModel& model, std::vector<PointTarget> targets,
                 const model::EvaluateOptions& options);
  // A cost over the parameter blocks `blocks` only (ascending indices into ParameterBlocks'
  // order); every other block is held at its value in `held`. Correct only when the targets do
  // not depend on the blocks left out (group_point_targets chooses `blocks` so).
  ModelPointCost(const model::BodyModel& model, std::vector<PointTarget> targets, const model::EvaluateOptions& options,
                 std::vector<int> blocks, const model::Params& held);

  // Copies from the cache of prepare() when `parameters` hold bit-identical values and the cache
  // has every Jacobian block asked for; otherwise poses the model itself.
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // Evaluates the cost at `parameters` (its blocks, in its order) into its own cache, with the
  // Jacobian blocks i where `jacobian_wanted[i]` (size: its number of blocks; nullptr: none). For
  // PosedPointsCallback, which prepares many costs on several threads before Ceres' Evaluate
  // calls: distinct costs may prepare at once, one cost must not prepare and evaluate at once.
  void prepare(double const* const* parameters, const std::vector<bool>* jacobian_wanted) const;

  const std::vector<PointTarget>& targets() const { return targets_; }
  // The ParameterBlocks indices of this cost's parameter blocks, in its order.
  const std::vector<int>& blocks() const { return blocks_; }

 private:
  const model::BodyModel& model_;
  std::vector<PointTarget> targets_;
  model::EvaluateOptions options_;                         // With the betas Jacobian.
  model::EvaluateOptions options_without_betas_jacobian_;  // The same, for calls that do not ask for it.
  std::vector<int> blocks_;
  int betas_slot_ = -1;  // Position of the betas block in blocks_, or -1.
  ParameterBlocks held_;
  std::vector<Eigen::Vector3i> local_corners_;  // Corner ids as rows of the evaluated subset.
  std::vector<int> first_residual_;             // Row of each target's first residual.
  // Poses the model at `parameters`: the work of Evaluate, without the cache.
  void compute(double const* const* parameters, double* residuals, double** jacobians) const;
  bool cache_matches(double const* const* parameters) const;

  // Reused storage. Ceres never evaluates one residual block on two threads at once.
  mutable model::ModelJacobian jacobian_;
  // prepare()'s cache: the values of its blocks (concatenated), the residuals, and each block's
  // Jacobian (row-major, empty when not prepared).
  mutable std::vector<double> cached_values_;
  mutable std::vector<double> cached_residuals_;
  mutable std::vector<std::vector<double>> cached_jacobians_;
};

}  // namespace varen::registration

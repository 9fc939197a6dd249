#pragma once
// Deterministic parallel data terms: Ceres runs on one thread, so it sums the residual blocks'
// costs and gradients in one fixed order, and this callback does the expensive part (posing the
// model and its Jacobian for every ModelPointCost) on several threads before Ceres' Evaluate
// calls, each cost into its own cache. A fit then gives bit-identical params at any thread count.

#include <ceres/evaluation_callback.h>

#include <vector>

#include "model_point_cost.h"

namespace varen::registration {

class PosedPointsCallback : public ceres::EvaluationCallback {
 public:
  // `threads`: as varen::model::resolve_threads (0 = every core).
  explicit PosedPointsCallback(int threads) : threads_(threads) {}

  // Prepares `cost` at the values in `parameters` (the user's parameter blocks of the cost, in its
  // order, which Ceres fills before PrepareForEvaluation), with the Jacobian of the blocks i where
  // `jacobian_wanted[i]` (the blocks not held constant). `cost` must outlive the callback's use
  // (the ceres::Problem owning it is destroyed first).
  void add(const ModelPointCost* cost, std::vector<double*> parameters, std::vector<bool> jacobian_wanted);

  // Throws what a cost's evaluation throws (varen::Error), after every cost finished.
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

 private:
  struct Entry {
    const ModelPointCost* cost;
    std::vector<double*> parameters;
    std::vector<bool> jacobian_wanted;
  };
  int threads_;
  std::vector<Entry> entries_;
};

}  // namespace varen::registration

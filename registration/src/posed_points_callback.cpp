#include "posed_points_callback.h"

#include <utility>

#include "varen/model/parallel_for.h"

namespace varen::registration {

void PosedPointsCallback::add(const ModelPointCost* cost, std::vector<double*> parameters,
                              std::vector<bool> jacobian_wanted) {
  entries_.push_back({cost, std::move(parameters), std::move(jacobian_wanted)});
}

void PosedPointsCallback::PrepareForEvaluation(bool evaluate_jacobians, bool /*new_evaluation_point*/) {
  // new_evaluation_point is not needed: each cost compares the values with its cache in Evaluate,
  // and a residual-only evaluation followed by a Jacobian one at the same point has to pose the
  // model again anyway (the Jacobian was not computed the first time).
  model::parallel_for_each_index(static_cast<int>(entries_.size()), threads_, [&](int i) {
    const Entry& entry = entries_[static_cast<size_t>(i)];
    entry.cost->prepare(entry.parameters.data(), evaluate_jacobians ? &entry.jacobian_wanted : nullptr);
  });
}

}  // namespace varen::registration

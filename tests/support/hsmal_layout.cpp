#include "support/hsmal_layout.h"

#include <set>

#include "varen/model/error.h"

namespace varen::testing {

model::BodyModel without_joints(const model::BodyModel& model, const std::vector<std::string>& removed) {
  const int J = model.num_joints();
  std::vector<char> gone(static_cast<size_t>(J), 0);
  for (const std::string& name : removed) {
    const int j = model.joint_index(name);
    if (j == 0) throw Error("without_joints: '" + name + "' is the root of model '" + model.name + "'");
    gone[static_cast<size_t>(j)] = 1;
  }
  // Where each joint's influence goes: itself when kept, else its nearest kept ancestor.
  std::vector<int> kept_as(static_cast<size_t>(J));
  std::vector<int> new_index(static_cast<size_t>(J), -1);
  int count = 0;
  for (int j = 0; j < J; ++j) {
    if (!gone[static_cast<size_t>(j)]) new_index[static_cast<size_t>(j)] = count++;
    kept_as[static_cast<size_t>(j)] = gone[static_cast<size_t>(j)] ? kept_as[static_cast<size_t>(model.parents[j])] : j;
  }

  model::BodyModel result = model;
  result.parents.clear();
  result.joint_names.clear();
  std::vector<Eigen::Triplet<double>> regressor;
  for (int j = 0; j < J; ++j) {
    if (gone[static_cast<size_t>(j)]) continue;
    const int parent = model.parents[static_cast<size_t>(j)];
    result.parents.push_back(parent < 0 ? -1 : new_index[static_cast<size_t>(kept_as[static_cast<size_t>(parent)])]);
    result.joint_names.push_back(model.joint_names[static_cast<size_t>(j)]);
    for (model::SparseRowMatrix::InnerIterator it(model.J_regressor, j); it; ++it)
      regressor.emplace_back(new_index[static_cast<size_t>(j)], static_cast<int>(it.col()), it.value());
  }
  result.J_regressor.resize(count, model.num_vertices());
  result.J_regressor.setFromTriplets(regressor.begin(), regressor.end());

  std::vector<Eigen::Triplet<double>> weights;
  for (int v = 0; v < model.num_vertices(); ++v)
    for (model::SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it)
      weights.emplace_back(v, new_index[static_cast<size_t>(kept_as[static_cast<size_t>(it.col())])], it.value());
  result.lbs_weights.resize(model.num_vertices(), count);
  result.lbs_weights.setFromTriplets(weights.begin(), weights.end());  // Duplicates are summed.

  result.parts.clear();
  for (const auto& [name, ids] : model.parts) {
    const int j = [&] {
      for (int k = 0; k < J; ++k)
        if (model.joint_names[static_cast<size_t>(k)] == name) return k;
      return -1;
    }();
    const std::string owner = j < 0 ? name : model.joint_names[static_cast<size_t>(kept_as[static_cast<size_t>(j)])];
    std::vector<int>& merged = result.parts[owner];
    merged.insert(merged.end(), ids.begin(), ids.end());
  }
  for (auto& [name, ids] : result.parts) {
    const std::set<int> sorted(ids.begin(), ids.end());
    ids.assign(sorted.begin(), sorted.end());
  }
  result.posedirs.resize(0, 0);
  result.muscles.reset();
  result.muscle_labels.resize(0);
  result.validate("without_joints(" + model.name + ")");
  return result;
}

model::BodyModel hsmal_layout(const model::BodyModel& model) { return without_joints(model, {"LScapula", "RScapula"}); }

}  // namespace varen::testing

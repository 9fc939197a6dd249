#include "varen/learning/star_learning.h"

#include <limits>
#include <map>
#include <set>

#include "varen/model/error.h"

namespace varen::learning {

StarGroups star_vertex_groups(const model::BodyModel& model, double activation_radius) {
  if (!(activation_radius > 0.0)) throw Error("STAR learning: activation_radius must be positive");
  const int J = model.num_joints(), V = model.num_vertices(), P = 4 * (J - 1) + 2;
  if (J < 2) throw Error("STAR learning: model '" + model.name + "' has no joint but the root");
  const Eigen::MatrixX3d joints = model.J_regressor * model.v_template;
  std::vector<std::vector<int>> neighbours(J);
  for (int j = 1; j < J; ++j) {
    neighbours[j].push_back(model.parents[j]);
    neighbours[model.parents[j]].push_back(j);
  }
  std::map<std::vector<int>, std::vector<int>> groups;  // Features read -> vertices.
  for (int v = 0; v < V; ++v) {
    std::vector<int> active;
    int nearest = 1;
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (int j = 1; j < J; ++j) {
      const double distance = (model.v_template.row(v) - joints.row(j)).norm();
      if (distance < activation_radius) active.push_back(j);
      if (distance < nearest_distance) nearest_distance = distance, nearest = j;
    }
    if (active.empty()) active.push_back(nearest);
    std::set<int> read;
    for (int j : active) {
      read.insert(j);
      read.insert(neighbours[j].begin(), neighbours[j].end());
    }
    read.erase(0);
    std::vector<int> features;
    for (int k : read)
      for (int c = 0; c < 4; ++c) features.push_back(4 * (k - 1) + c);
    features.push_back(P - 2);
    features.push_back(P - 1);
    groups[features].push_back(v);
  }
  StarGroups out;
  out.selection = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(groups.size()), P);
  int i = 0;
  for (auto& [features, vertices] : groups) {
    for (int f : features) out.selection(i, f) = 1.0;
    out.vertex_lists.push_back(std::move(vertices));
    ++i;
  }
  return out;
}

MuscleLearningResult learn_star_deformer(const model::BodyModel& model, const DeformationStatistics& statistics,
                                         const StarLearningOptions& options) {
  const StarGroups groups = star_vertex_groups(model, options.activation_radius);
  return fit_selected_decoders(model, statistics, groups.vertex_lists, groups.selection, options.fit);
}

}  // namespace varen::learning

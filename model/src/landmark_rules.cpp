#include "varen/model/landmark_rules.h"

#include <limits>

#include "varen/model/error.h"

namespace varen::model {
namespace {

// The candidate vertices: the low-resolution prefix, restricted to `parts` when there are any.
std::vector<int> candidates(const BodyModel& model, const LandmarkRule& rule, const std::string& source) {
  std::vector<int> ids;
  if (rule.parts.empty()) {
    for (int v = 0; v < model.low_res_vertex_count; ++v) ids.push_back(v);
    return ids;
  }
  std::vector<char> wanted(static_cast<size_t>(model.low_res_vertex_count), 0);
  for (const std::string& part : rule.parts) {
    const auto found = model.parts.find(part);
    if (found == model.parts.end())
      throw key_error(source, "landmarks." + rule.name, "model '" + model.name + "' has no part '" + part + "'");
    for (int v : found->second)
      if (v < model.low_res_vertex_count) wanted[static_cast<size_t>(v)] = 1;
  }
  for (int v = 0; v < model.low_res_vertex_count; ++v)
    if (wanted[static_cast<size_t>(v)]) ids.push_back(v);
  if (ids.empty())
    throw key_error(source, "landmarks." + rule.name, "its parts have no low-resolution vertex");
  return ids;
}

Eigen::Vector3d near_point(const BodyModel& model, const LandmarkRule& rule, const std::string& source) {
  Eigen::Vector3d point = rule.offset;
  for (const auto& [joint, weight] : rule.joints) {
    int index = -1;
    for (size_t j = 0; j < model.joint_names.size(); ++j)
      if (model.joint_names[j] == joint) index = static_cast<int>(j);
    if (index < 0)
      throw key_error(source, "landmarks." + rule.name, "model '" + model.name + "' has no joint '" + joint + "'");
    Eigen::Vector3d rest = Eigen::Vector3d::Zero();
    for (SparseRowMatrix::InnerIterator it(model.J_regressor, index); it; ++it)
      rest += it.value() * model.v_template.row(it.col()).transpose();
    point += weight * rest;
  }
  return point;
}

}  // namespace

int resolve_landmark_rule(const BodyModel& model, const LandmarkRule& rule, const std::string& source) {
  if (rule.kind == LandmarkRule::Kind::Vertex) {
    const auto found = rule.vertices.find(model.name);
    if (found == rule.vertices.end())
      throw key_error(source, "landmarks." + rule.name + ".vertex", "no vertex for model '" + model.name + "'");
    if (found->second < 0 || found->second >= model.num_vertices())
      throw key_error(source, "landmarks." + rule.name + ".vertex",
                      "vertex " + std::to_string(found->second) + " outside [0, " +
                          std::to_string(model.num_vertices()) + ")");
    return found->second;
  }
  const Eigen::Vector3d point =
      rule.kind == LandmarkRule::Kind::Near ? near_point(model, rule, source) : Eigen::Vector3d::Zero();
  int best = -1;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int v : candidates(model, rule, source)) {
    const Eigen::Vector3d p = model.v_template.row(v).transpose();
    const double score = rule.kind == LandmarkRule::Kind::Extreme ? p.dot(rule.direction) : -(p - point).squaredNorm();
    if (score > best_score) best_score = score, best = v;
  }
  return best;
}

LandmarkResolution resolve_landmarks(const BodyModel& model, const std::vector<LandmarkRule>& rules,
                                     bool override_model, const std::string& source) {
  LandmarkResolution result;
  for (const auto& [name, vertex] : model.landmarks) result.landmarks[name] = {vertex, LandmarkOrigin::Model};
  for (const LandmarkRule& rule : rules) {
    if (!override_model && model.landmarks.count(rule.name)) continue;
    try {
      const int vertex = resolve_landmark_rule(model, rule, source);
      result.landmarks[rule.name] = {vertex, LandmarkOrigin::Rule};
    } catch (const Error&) {
      // Without the file name: the caller reports every skipped rule of the file in one line.
      try {
        resolve_landmark_rule(model, rule, "");
      } catch (const Error& error) {
        result.skipped.push_back(error.what());
      }
    }
  }
  return result;
}

}  // namespace varen::model

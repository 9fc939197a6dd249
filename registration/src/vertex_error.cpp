#include "varen/registration/vertex_error.h"

#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/config_names.h"
#include "varen/model/io/json_config.h"

namespace varen::registration {

VertexErrorConfig read_vertex_error_config(const std::string& path, const model::BodyModel& model) {
  const nlohmann::json document = model::read_json_file(path);
  const model::JsonField root(document, path);
  root.expect_keys({"description", "excluded_parts"});
  VertexErrorConfig config;
  config.source = path;
  if (!root.has("excluded_parts")) return config;
  for (const model::JsonField& part : root["excluded_parts"].elements())
    if (model::config_part(model, part.text(), path, part.path())) config.excluded_parts.push_back(part.text());
  return config;
}

std::string shipped_vertex_error_config_path() {
  return std::string(VAREN_SOURCE_DIR) + "/share/configs/vertex_error.json";
}

std::vector<int> vertices_outside_parts(const model::BodyModel& model, const std::vector<std::string>& excluded_parts) {
  std::vector<bool> excluded(static_cast<size_t>(model.num_vertices()), false);
  for (const std::string& name : excluded_parts) {
    const auto part = model.parts.find(name);
    if (part == model.parts.end()) {
      std::string known;
      for (const auto& entry : model.parts) known += (known.empty() ? "" : ", ") + entry.first;
      throw Error("model '" + model.name + "': '" + name + "' is not a part (known: " + known + ")");
    }
    for (int v : part->second) excluded[static_cast<size_t>(v)] = true;
  }
  std::vector<int> kept;
  for (size_t v = 0; v < excluded.size(); ++v)
    if (!excluded[v]) kept.push_back(static_cast<int>(v));
  return kept;
}

DistanceStats vertex_error(const Eigen::MatrixX3d& fitted, const Eigen::MatrixX3d& truth,
                           const std::vector<int>& vertices) {
  if (fitted.rows() != truth.rows())
    throw Error("vertex error: the fitted mesh has " + std::to_string(fitted.rows()) + " vertices, the ground truth " +
                std::to_string(truth.rows()) + " (expected the same topology)");
  std::vector<double> distances;
  if (vertices.empty()) {
    for (Eigen::Index v = 0; v < fitted.rows(); ++v) distances.push_back((fitted.row(v) - truth.row(v)).norm());
  } else {
    for (int v : vertices) {
      if (v < 0 || v >= fitted.rows())
        throw Error("vertex error: vertex id " + std::to_string(v) + " outside [0, " + std::to_string(fitted.rows()) +
                    ")");
      distances.push_back((fitted.row(v) - truth.row(v)).norm());
    }
  }
  return distance_stats_mm(std::move(distances));
}

DistanceStats vertex_error(const model::BodyModel& model, const model::Params& fitted, const Eigen::MatrixX3d& truth,
                           const VertexErrorConfig& config, model::PoseCorrectives correctives) {
  model::EvaluateOptions options;
  options.correctives = correctives;
  const Eigen::MatrixX3d vertices = model::evaluate(model, fitted, options).vertices;
  const std::vector<int> kept = vertices_outside_parts(model, config.excluded_parts);
  if (kept.empty()) throw Error("vertex error: the excluded parts cover every vertex of model " + model.name);
  return vertex_error(vertices, truth, kept);
}

}  // namespace varen::registration

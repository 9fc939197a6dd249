#include "varen/registration/vertex_error.h"

#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"

namespace varen::registration {

VertexErrorConfig read_vertex_error_config(const std::string& path, const model::BodyModel& model) {
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::parse_error& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  if (!document.is_object()) throw file_error(path, "expected a JSON object");
  for (const auto& item : document.items())
    if (item.key() != "excluded_parts" && item.key() != "description")
      throw key_error(path, item.key(), "unknown key (expected one of: description, excluded_parts)");
  VertexErrorConfig config;
  config.source = path;
  if (!document.contains("excluded_parts")) return config;
  const nlohmann::json& parts = document["excluded_parts"];
  if (!parts.is_array()) throw key_error(path, "excluded_parts", "expected a list of part names, got " + parts.dump());
  for (const nlohmann::json& part : parts) {
    if (!part.is_string()) throw key_error(path, "excluded_parts", "expected part names, got " + part.dump());
    const std::string name = part.get<std::string>();
    if (!model.parts.count(name)) {
      std::string known;
      for (const auto& entry : model.parts) known += (known.empty() ? "" : ", ") + entry.first;
      throw key_error(path, "excluded_parts", "'" + name + "' is not a part of model " + model.name + " (known: " + known + ")");
    }
    config.excluded_parts.push_back(name);
  }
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

DistanceStats vertex_error(const Eigen::MatrixX3d& fitted, const Eigen::MatrixX3d& truth, const std::vector<int>& vertices) {
  if (fitted.rows() != truth.rows())
    throw Error("vertex error: the fitted mesh has " + std::to_string(fitted.rows()) + " vertices, the ground truth " +
                std::to_string(truth.rows()) + " (expected the same topology)");
  std::vector<double> distances;
  if (vertices.empty()) {
    for (Eigen::Index v = 0; v < fitted.rows(); ++v) distances.push_back((fitted.row(v) - truth.row(v)).norm());
  } else {
    for (int v : vertices) {
      if (v < 0 || v >= fitted.rows())
        throw Error("vertex error: vertex id " + std::to_string(v) + " outside [0, " + std::to_string(fitted.rows()) + ")");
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

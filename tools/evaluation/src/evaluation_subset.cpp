#include "varen/tools/evaluation/evaluation_subset.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/io/json_fields.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"
#include "varen/registration/vertex_error.h"

namespace varen::tools {

std::string default_evaluation_config_path() {
  return (std::filesystem::path(VAREN_SOURCE_DIR) / "share" / "configs" / "evaluation.json").string();
}

EvaluationConfig read_evaluation_config(const std::string& path) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  if (!root.is_object()) throw file_error(path, "expected a JSON object");
  for (const auto& [key, value] : root.items()) {
    if (key != "description" && key != "exclude_parts") {
      throw key_error(path, key, "unknown key (known: description, exclude_parts)");
    }
  }
  EvaluationConfig config;
  config.source = path;
  config.exclude_parts = model::json_fields::texts(model::json_fields::member(root, "exclude_parts", "", path), "exclude_parts", path);
  return config;
}

std::vector<int> evaluation_vertices(const model::BodyModel& model, const EvaluationConfig& config) {
  for (size_t i = 0; i < config.exclude_parts.size(); ++i) {
    const std::string& name = config.exclude_parts[i];
    if (model.parts.count(name) == 0) {
      std::string known;
      for (const auto& [other, ids] : model.parts) known += (known.empty() ? "" : ", ") + other;
      throw key_error(config.source, "exclude_parts[" + std::to_string(i) + "]",
                      "'" + name + "' is not a part of model '" + model.name + "' (known: " + known + ")");
    }
  }
  std::vector<int> kept = registration::vertices_outside_parts(model, config.exclude_parts);
  if (kept.empty()) throw key_error(config.source, "exclude_parts", "leaves no vertex of model '" + model.name + "'");
  return kept;
}

}  // namespace varen::tools

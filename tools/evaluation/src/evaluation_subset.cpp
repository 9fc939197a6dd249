#include "varen/tools/evaluation/evaluation_subset.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/registration/vertex_error.h"

namespace varen::tools {

std::string default_evaluation_config_path() {
  return (std::filesystem::path(VAREN_SOURCE_DIR) / "share" / "configs" / "evaluation.json").string();
}

EvaluationConfig read_evaluation_config(const std::string& path) {
  const nlohmann::json document = model::read_json_file(path);
  const model::JsonField root(document, path);
  root.expect_keys({"description", "exclude_parts"});
  EvaluationConfig config;
  config.source = path;
  config.exclude_parts = root["exclude_parts"].texts();
  return config;
}

std::vector<int> evaluation_vertices(const model::BodyModel& model, const EvaluationConfig& config) {
  for (size_t i = 0; i < config.exclude_parts.size(); ++i) {
    const std::string& name = config.exclude_parts[i];
    if (model.parts.count(name) == 0) {
      std::vector<std::string> known;
      for (const auto& [other, ids] : model.parts) known.push_back(other);
      throw key_error(
          config.source, "exclude_parts[" + std::to_string(i) + "]",
          "'" + name + "' is not a part of model '" + model.name + "' (known: " + model::known_names(known) + ")");
    }
  }
  std::vector<int> kept = registration::vertices_outside_parts(model, config.exclude_parts);
  if (kept.empty()) throw key_error(config.source, "exclude_parts", "leaves no vertex of model '" + model.name + "'");
  return kept;
}

}  // namespace varen::tools

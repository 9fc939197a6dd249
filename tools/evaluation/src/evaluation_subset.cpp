#include "varen/tools/evaluation/evaluation_subset.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/config_names.h"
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
  std::vector<std::string> excluded;
  for (size_t i = 0; i < config.exclude_parts.size(); ++i)
    if (model::config_part(model, config.exclude_parts[i], config.source, "exclude_parts[" + std::to_string(i) + "]"))
      excluded.push_back(config.exclude_parts[i]);
  std::vector<int> kept = registration::vertices_outside_parts(model, excluded);
  if (kept.empty()) throw key_error(config.source, "exclude_parts", "leaves no vertex of model '" + model.name + "'");
  return kept;
}

}  // namespace varen::tools

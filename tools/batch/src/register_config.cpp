#include "varen/tools/batch/register_config.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/io/json_fields.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"
#include "varen/registration/refine_config.h"
#include "varen/tools/batch/content_hash.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

nlohmann::json parse_json_file(const std::string& path) {
  try {
    return nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
}

// The schedule a run config key names: a path (relative to the config's folder) or an inline object.
registration::Schedule read_named_schedule(const nlohmann::json& value, const std::string& key,
                                           const std::string& config_path, const model::BodyModel& model,
                                           std::string& source, std::string& hash) {
  nlohmann::json document;
  if (value.is_string()) {
    fs::path path = value.get<std::string>();
    if (path.is_relative()) path = fs::path(config_path).parent_path() / path;
    source = path.string();
    if (!fs::is_regular_file(path)) throw key_error(config_path, key, "no schedule file " + source);
    document = parse_json_file(source);
  } else if (value.is_object()) {
    source = config_path + ":" + key;
    document = value;
  } else {
    throw key_error(config_path, key, "expected a schedule file name or a schedule object");
  }
  hash = crc32_hex(document.dump());
  return registration::parse_schedule(document, source, model);
}

// The file a run config key names (a path relative to the config's folder), or `fallback`.
std::string named_config_path(const nlohmann::json& document, const std::string& key, const std::string& fallback,
                              const std::string& config_path) {
  if (!document.contains(key)) return fallback;
  fs::path path = model::json_fields::text(document[key], key, config_path);
  if (path.is_relative()) path = fs::path(config_path).parent_path() / path;
  if (!fs::is_regular_file(path)) throw key_error(config_path, key, "no such config file " + path.string());
  return path.string();
}

}  // namespace

std::string shipped_register_config_path() {
  return (fs::path(VAREN_SOURCE_DIR) / "share" / "configs" / "register.json").string();
}

RegisterConfig read_register_config(const std::string& path, const model::BodyModel& model) {
  RegisterConfig config;
  config.source = path.empty() ? shipped_register_config_path() : path;
  if (!fs::is_regular_file(config.source)) throw file_error(config.source, "no such run config file");
  const nlohmann::json document = parse_json_file(config.source);
  if (!document.is_object()) throw file_error(config.source, "expected a JSON object");
  for (const auto& [key, value] : document.items()) {
    if (key != "description" && key != "prototype_schedule" && key != "tracking_schedule" && key != "scan_points" &&
        key != "clean_seed" && key != "max_scan_to_mesh_mm" && key != "postclean_config" && key != "refine_config" &&
        key != "quality_config")
      throw key_error(config.source, key, "unknown key (known: prototype_schedule, tracking_schedule, scan_points, "
                                          "clean_seed, max_scan_to_mesh_mm, postclean_config, refine_config, "
                                          "quality_config, description)");
  }
  const std::string configs_dir = (fs::path(VAREN_SOURCE_DIR) / "share" / "configs").string();
  const nlohmann::json prototype = document.value("prototype_schedule", nlohmann::json(configs_dir + "/prototype.json"));
  const nlohmann::json tracking = document.value("tracking_schedule", nlohmann::json(configs_dir + "/tracking.json"));
  config.prototype = read_named_schedule(prototype, "prototype_schedule", config.source, model,
                                         config.prototype_source, config.prototype_hash);
  config.tracking = read_named_schedule(tracking, "tracking_schedule", config.source, model, config.tracking_source,
                                        config.tracking_hash);
  if (document.contains("scan_points")) {
    config.scan_points = model::json_fields::integer(document["scan_points"], "scan_points", config.source);
    if (config.scan_points < 100) throw key_error(config.source, "scan_points", "expected at least 100 points");
  }
  if (document.contains("clean_seed")) {
    const int seed = model::json_fields::integer(document["clean_seed"], "clean_seed", config.source);
    if (seed < 0) throw key_error(config.source, "clean_seed", "expected a non-negative integer");
    config.clean_seed = static_cast<std::uint64_t>(seed);
  }
  if (document.contains("max_scan_to_mesh_mm")) {
    config.max_scan_to_mesh_mm = model::json_fields::number(document["max_scan_to_mesh_mm"], "max_scan_to_mesh_mm", config.source);
    if (!(config.max_scan_to_mesh_mm > 0.0)) throw key_error(config.source, "max_scan_to_mesh_mm", "expected a positive number");
  }
  config.postclean_source =
      named_config_path(document, "postclean_config", cleaning::default_postclean_config_path(), config.source);
  config.postclean = cleaning::read_postclean_config(config.postclean_source);
  config.postclean_hash = file_crc32_hex(config.postclean_source);
  config.refine_source =
      named_config_path(document, "refine_config", registration::shipped_refine_config_path(), config.source);
  config.refine = registration::read_refine_options(config.refine_source);
  config.refine_hash = file_crc32_hex(config.refine_source);
  config.quality_source =
      named_config_path(document, "quality_config", registration::shipped_quality_config_path(), config.source);
  config.quality = registration::read_quality_config(config.quality_source, model);
  config.quality_hash = file_crc32_hex(config.quality_source);
  const nlohmann::json resolved = {{"prototype_schedule", config.prototype_hash},
                                   {"tracking_schedule", config.tracking_hash},
                                   {"scan_points", config.scan_points},
                                   {"clean_seed", config.clean_seed},
                                   {"max_scan_to_mesh_mm", config.max_scan_to_mesh_mm},
                                   {"postclean_config", config.postclean_hash},
                                   {"refine_config", config.refine_hash},
                                   {"quality_config", config.quality_hash}};
  config.hash = crc32_hex(resolved.dump());
  return config;
}

}  // namespace varen::tools

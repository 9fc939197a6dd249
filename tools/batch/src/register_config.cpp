#include "varen/tools/batch/register_config.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/registration/refine_config.h"
#include "varen/tools/batch/content_hash.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

// The schedule a run config key names: a path (relative to the config's folder) or an inline object.
registration::Schedule read_named_schedule(const model::JsonField& field, const model::BodyModel& model,
                                           std::string& source, std::string& hash) {
  nlohmann::json document;
  if (field.value().is_string()) {
    fs::path path = field.text();
    if (path.is_relative()) path = fs::path(field.source()).parent_path() / path;
    source = path.string();
    if (!fs::is_regular_file(path)) throw field.error("no schedule file " + source);
    document = model::read_json_file(source);
  } else if (field.value().is_object()) {
    source = field.source() + ":" + field.path();
    document = field.value();
  } else {
    throw field.error("expected a schedule file name or a schedule object");
  }
  hash = crc32_hex(document.dump());
  return registration::parse_schedule(document, source, model);
}

// The file a run config key names (a path relative to the config's folder), or `fallback`.
std::string named_config_path(const model::JsonField& document, const std::string& key, const std::string& fallback) {
  if (!document.has(key)) return fallback;
  const model::JsonField field = document[key];
  fs::path path = field.text();
  if (path.is_relative()) path = fs::path(document.source()).parent_path() / path;
  if (!fs::is_regular_file(path)) throw field.error("no such config file " + path.string());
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
  const nlohmann::json document = model::read_json_file(config.source);
  const model::JsonField root(document, config.source);
  root.expect_keys({"prototype_schedule", "tracking_schedule", "scan_points", "clean_seed", "postclean_config",
                    "refine_config", "quality_config", "personal_shape_config", "personal_shape_above_mm",
                    "personal_shape_landmark_reach_mm", "far_point_mm", "max_far_fraction", "withheld_flags",
                    "export_flagged", "description"});
  const std::string configs_dir = (fs::path(VAREN_SOURCE_DIR) / "share" / "configs").string();
  const nlohmann::json default_prototype = configs_dir + "/prototype.json";
  const nlohmann::json default_tracking = configs_dir + "/tracking.json";
  config.prototype = read_named_schedule(root.has("prototype_schedule")
                                             ? root["prototype_schedule"]
                                             : model::JsonField(default_prototype, config.source, "prototype_schedule"),
                                         model, config.prototype_source, config.prototype_hash);
  config.tracking = read_named_schedule(root.has("tracking_schedule")
                                            ? root["tracking_schedule"]
                                            : model::JsonField(default_tracking, config.source, "tracking_schedule"),
                                        model, config.tracking_source, config.tracking_hash);
  if (root.has("scan_points")) {
    config.scan_points = root["scan_points"].integer();
    if (config.scan_points < 100) throw root["scan_points"].error("expected at least 100 points");
  }
  if (root.has("clean_seed")) {
    const int seed = root["clean_seed"].integer();
    if (seed < 0) throw root["clean_seed"].error("expected a non-negative integer");
    config.clean_seed = static_cast<std::uint64_t>(seed);
  }
  if (root.has("far_point_mm")) {
    const double far_point_mm = root["far_point_mm"].number();
    if (!(far_point_mm > 0.0)) throw root["far_point_mm"].error("expected a positive distance in millimetres");
    config.screening.far_point_distance = 1e-3 * far_point_mm;
  }
  if (root.has("max_far_fraction")) {
    config.screening.max_far_fraction = root["max_far_fraction"].number();
    if (!(config.screening.max_far_fraction >= 0.0 && config.screening.max_far_fraction <= 1.0))
      throw root["max_far_fraction"].error("expected a fraction in [0, 1]");
  }
  if (root.has("withheld_flags")) {
    if (!root["withheld_flags"].value().is_array()) throw root["withheld_flags"].error("expected a list of flag names");
    config.screening.withheld_flags = root["withheld_flags"].texts();
  }
  if (root.has("export_flagged")) config.screening.export_flagged = root["export_flagged"].boolean();
  config.postclean_source = named_config_path(root, "postclean_config", cleaning::default_postclean_config_path());
  config.postclean = cleaning::read_postclean_config(config.postclean_source);
  config.postclean_hash = file_crc32_hex(config.postclean_source);
  config.refine_source = named_config_path(root, "refine_config", registration::shipped_refine_config_path());
  config.refine = registration::read_refine_options(config.refine_source);
  config.refine_hash = file_crc32_hex(config.refine_source);
  if (root.has("personal_shape_above_mm")) {
    config.personal_shape_above_mm = root["personal_shape_above_mm"].number();
    if (!(config.personal_shape_above_mm >= 0.0))
      throw root["personal_shape_above_mm"].error("expected a number >= 0");
  }
  if (root.has("personal_shape_landmark_reach_mm")) {
    config.personal_shape_landmark_reach_mm = root["personal_shape_landmark_reach_mm"].number();
    if (!(config.personal_shape_landmark_reach_mm >= 0.0))
      throw root["personal_shape_landmark_reach_mm"].error("expected a number >= 0");
  }
  if (root.has("personal_shape_config") && root["personal_shape_config"].value().is_null()) {
    config.personal_shape_hash = "none";
  } else {
    config.personal_shape_source =
        named_config_path(root, "personal_shape_config", registration::shipped_personal_shape_config_path());
    config.personal_shape = registration::read_refine_options(config.personal_shape_source);
    config.personal_shape_hash = file_crc32_hex(config.personal_shape_source);
  }
  config.quality_source = named_config_path(root, "quality_config", registration::shipped_quality_config_path());
  config.quality = registration::read_quality_config(config.quality_source, model);
  config.quality_hash = file_crc32_hex(config.quality_source);
  const nlohmann::json resolved = {{"prototype_schedule", config.prototype_hash},
                                   {"tracking_schedule", config.tracking_hash},
                                   {"scan_points", config.scan_points},
                                   {"clean_seed", config.clean_seed},
                                   {"postclean_config", config.postclean_hash},
                                   {"refine_config", config.refine_hash},
                                   {"quality_config", config.quality_hash},
                                   {"personal_shape_config", config.personal_shape_hash},
                                   {"personal_shape_above_mm", config.personal_shape_above_mm},
                                   {"personal_shape_landmark_reach_mm", config.personal_shape_landmark_reach_mm},
                                   // They decide the fit_misses_scan flag in metrics.json; the
                                   // export's choices (withheld_flags, export_flagged) are applied
                                   // when alignments.npz is rebuilt and need no recomputation.
                                   {"far_point_mm", 1e3 * config.screening.far_point_distance},
                                   {"max_far_fraction", config.screening.max_far_fraction}};
  config.hash = crc32_hex(resolved.dump());
  return config;
}

}  // namespace varen::tools

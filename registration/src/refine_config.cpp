#include "varen/registration/refine_config.h"

#include <nlohmann/json.hpp>

#include <map>
#include <vector>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"

namespace varen::registration {

namespace {

// The scalar keys of `root` into `options`; "coarse_stages" is left to the caller.
void parse_refine_fields(const model::JsonField& root, RefineOptions& options, bool stages_allowed) {
  // Key -> (field, scale from the file's unit to the field's, least value, whether the least is allowed).
  struct Field {
    double* value;
    double scale;
    double least;
    bool least_allowed;
  };
  const std::map<std::string, Field> fields = {
      {"scan_to_mesh_weight", {&options.scan_to_mesh_weight, 1.0, 0.0, true}},
      {"mesh_to_scan_weight", {&options.mesh_to_scan_weight, 1.0, 0.0, true}},
      {"arap_weight", {&options.arap_weight, 1.0, 0.0, true}},
      {"coupling_weight", {&options.coupling_weight, 1.0, 0.0, false}},
      {"coupling_weight_no_data", {&options.coupling_weight_no_data, 1.0, 0.0, false}},
      {"data_radius_mm", {&options.data_radius, 1e-3, 0.0, false}},
      {"max_distance_mm", {&options.max_distance, 1e-3, 0.0, false}},
      {"max_normal_angle_deg", {&options.max_normal_angle_deg, 1.0, 0.0, false}},
      {"robust_scale_mm", {&options.robust_scale, 1e-3, 0.0, false}},
      {"tolerance_mm", {&options.tolerance, 1e-3, 0.0, true}},
      {"coarse_stages_above_mm", {&options.coarse_stages_above, 1e-3, 0.0, true}},
  };
  const std::map<std::string, int*> counts = {{"outer_iterations", &options.outer_iterations},
                                              {"arap_iterations", &options.arap_iterations}};
  std::vector<std::string> known = {"description", "outer_iterations", "arap_iterations"};
  if (stages_allowed) known.push_back("intersection_revert_rings");
  if (stages_allowed) known.push_back("coarse_stages");
  if (stages_allowed) known.push_back("extend_without_data");
  for (const auto& [name, unused] : fields) known.push_back(name);
  root.expect_keys(known);
  for (const auto& [key, value] : root.members()) {
    if (key == "description" || key == "coarse_stages") continue;
    if (key == "extend_without_data") {
      options.extend_without_data = value.boolean();
      continue;
    }
    if (key == "intersection_revert_rings") {
      const int rings = value.integer();
      if (rings < 0) throw value.error("expected an integer >= 0 (0 keeps them), got " + value.value().dump());
      options.intersection_revert_rings = rings;
      continue;
    }
    if (const auto count = counts.find(key); count != counts.end()) {
      const int n = value.integer();
      if (n < 1) throw value.error("expected an integer >= 1, got " + value.value().dump());
      *count->second = n;
      continue;
    }
    const Field& f = fields.at(key);
    const double x = value.number();
    if (!(f.least_allowed ? x >= f.least : x > f.least))
      throw value.error(std::string("expected a number ") + (f.least_allowed ? ">= 0" : "> 0") + ", got " +
                        value.value().dump());
    *f.value = f.scale * x;
  }
}

}  // namespace

RefineOptions parse_refine_options(const nlohmann::json& document, const std::string& source,
                                   const RefineOptions& defaults) {
  const model::JsonField root(document, source);
  RefineOptions options = defaults;
  parse_refine_fields(root, options, true);
  if (root.has("coarse_stages")) {
    options.coarse_stages.clear();
    for (const model::JsonField& stage : root["coarse_stages"].elements()) {
      RefineOptions stage_options = options;
      stage_options.coarse_stages.clear();
      parse_refine_fields(stage, stage_options, false);
      options.coarse_stages.push_back(std::move(stage_options));
    }
  }
  return options;
}

RefineOptions read_refine_options(const std::string& path, const RefineOptions& defaults) {
  return parse_refine_options(model::read_json_file(path), path, defaults);
}

std::string shipped_refine_config_path() { return std::string(VAREN_SOURCE_DIR) + "/share/configs/refine.json"; }

std::string shipped_personal_shape_config_path() {
  return std::string(VAREN_SOURCE_DIR) + "/share/configs/personal_shape.json";
}

}  // namespace varen::registration

#include "varen/registration/refine_config.h"

#include <nlohmann/json.hpp>

#include <map>

#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"

namespace varen::registration {

RefineOptions parse_refine_options(const nlohmann::json& document, const std::string& source,
                                   const RefineOptions& defaults) {
  if (!document.is_object()) throw file_error(source, "expected a JSON object");
  RefineOptions options = defaults;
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
  };
  const std::map<std::string, int*> counts = {{"outer_iterations", &options.outer_iterations},
                                              {"arap_iterations", &options.arap_iterations}};
  for (const auto& item : document.items()) {
    const std::string& key = item.key();
    const nlohmann::json& value = item.value();
    if (key == "description") continue;
    if (const auto count = counts.find(key); count != counts.end()) {
      if (!value.is_number_integer() || value.get<long long>() < 1)
        throw key_error(source, key, "expected an integer >= 1, got " + value.dump());
      *count->second = value.get<int>();
      continue;
    }
    const auto field = fields.find(key);
    if (field == fields.end()) {
      std::string known = "description, outer_iterations, arap_iterations";
      for (const auto& [name, unused] : fields) known += ", " + name;
      throw key_error(source, key, "unknown key (expected one of: " + known + ")");
    }
    const Field& f = field->second;
    const bool ok = value.is_number() && (f.least_allowed ? value.get<double>() >= f.least : value.get<double>() > f.least);
    if (!ok)
      throw key_error(source, key, std::string("expected a number ") + (f.least_allowed ? ">= 0" : "> 0") + ", got " +
                                       value.dump());
    *f.value = f.scale * value.get<double>();
  }
  return options;
}

RefineOptions read_refine_options(const std::string& path, const RefineOptions& defaults) {
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::parse_error& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  return parse_refine_options(document, path, defaults);
}

std::string shipped_refine_config_path() { return std::string(VAREN_SOURCE_DIR) + "/share/configs/refine.json"; }

}  // namespace varen::registration

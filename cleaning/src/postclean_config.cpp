#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "varen/cleaning/box_postclean.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"

namespace varen::cleaning {

namespace {

using nlohmann::json;

double positive_metres(const json& document, const char* key, double fallback, const std::string& path) {
  if (!document.contains(key)) return fallback;
  const json& value = document[key];
  if (!value.is_number() || !(value.get<double>() >= 0.0) || !std::isfinite(value.get<double>()))
    throw key_error(path, key, "expected a distance in metres >= 0, got " + value.dump());
  return value.get<double>();
}

BoxGroup parse_group(const json& object, const std::string& path, const std::string& key) {
  if (!object.is_object() || !object.contains("name") || !object["name"].is_string())
    throw key_error(path, key, "expected an object with a string 'name' and a list 'parts'");
  BoxGroup group;
  group.name = object["name"].get<std::string>();
  if (!object.contains("parts") || !object["parts"].is_array() || object["parts"].empty())
    throw key_error(path, key + ".parts", "expected a non-empty list of part names");
  for (const json& part : object["parts"]) {
    if (!part.is_string()) throw key_error(path, key + ".parts", "expected part names (strings), got " + part.dump());
    group.parts.push_back(part.get<std::string>());
  }
  return group;
}

}  // namespace

PostcleanOptions read_postclean_config(const std::string& path) {
  json document;
  try {
    document = json::parse(read_file(path));
  } catch (const json::parse_error& error) {
    throw file_error(path, std::string("not valid JSON: ") + error.what());
  }
  if (!document.is_object()) throw file_error(path, "expected a JSON object");
  PostcleanOptions options;
  options.margin = positive_metres(document, "margin", options.margin, path);
  options.max_distance_threshold =
      positive_metres(document, "max_distance_threshold", options.max_distance_threshold, path);
  options.max_point_distance = positive_metres(document, "max_point_distance", options.max_point_distance, path);
  if (!document.contains("groups") || !document["groups"].is_array() || document["groups"].empty())
    throw key_error(path, "groups", "expected a non-empty list of {\"name\", \"parts\"} objects");
  for (std::size_t g = 0; g < document["groups"].size(); ++g)
    options.groups.push_back(parse_group(document["groups"][g], path, "groups[" + std::to_string(g) + "]"));
  return options;
}

std::string default_postclean_config_path() {
  if (const char* path = std::getenv("VAREN_POSTCLEAN_CONFIG")) return path;
  return (std::filesystem::path(VAREN_SOURCE_DIR) / "share" / "configs" / "postclean.json").string();
}

}  // namespace varen::cleaning

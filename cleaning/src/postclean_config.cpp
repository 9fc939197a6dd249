#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "varen/cleaning/box_postclean.h"
#include "varen/model/error.h"
#include "varen/model/io/json_config.h"

namespace varen::cleaning {

namespace {

using model::JsonField;
using nlohmann::json;

double positive_metres(const JsonField& document, const char* key, double fallback) {
  if (!document.has(key)) return fallback;
  const JsonField value = document[key];
  if (!value.value().is_number() || !(value.number() >= 0.0))
    throw value.error("expected a distance in metres >= 0, got " + value.value().dump());
  return value.number();
}

BoxGroup parse_group(const JsonField& object) {
  object.expect_keys({"name", "parts"});
  BoxGroup group;
  group.name = object["name"].text();
  const JsonField parts = object["parts"];
  if (!parts.value().is_array() || parts.value().empty()) throw parts.error("expected a non-empty list of part names");
  group.parts = parts.texts();
  return group;
}

}  // namespace

PostcleanOptions read_postclean_config(const std::string& path) {
  const json document = model::read_json_file(path);
  const JsonField root(document, path);
  root.expect_keys({"description", "margin", "max_distance_threshold", "max_point_distance", "groups"});
  PostcleanOptions options;
  options.groups_source = path;
  options.margin = positive_metres(root, "margin", options.margin);
  options.max_distance_threshold = positive_metres(root, "max_distance_threshold", options.max_distance_threshold);
  // null: no distance cut (the default), so a config can say so explicitly.
  if (root.has("max_point_distance") && root["max_point_distance"].value().is_null())
    options.max_point_distance = std::numeric_limits<double>::infinity();
  else
    options.max_point_distance = positive_metres(root, "max_point_distance", options.max_point_distance);
  if (!root.has("groups") || !root["groups"].value().is_array() || root["groups"].value().empty())
    throw key_error(path, "groups", "expected a non-empty list of {\"name\", \"parts\"} objects");
  for (const JsonField& group : root["groups"].elements()) options.groups.push_back(parse_group(group));
  return options;
}

std::string default_postclean_config_path() {
  if (const char* path = std::getenv("VAREN_POSTCLEAN_CONFIG")) return path;
  return (std::filesystem::path(VAREN_SOURCE_DIR) / "share" / "configs" / "postclean.json").string();
}

}  // namespace varen::cleaning

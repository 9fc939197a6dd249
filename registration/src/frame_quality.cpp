#include "varen/registration/frame_quality.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <set>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/registration/correspondences.h"

namespace varen::registration {
namespace {

using nlohmann::json;

std::string known_parts(const model::BodyModel& model) {
  std::string list;
  for (const auto& [name, ids] : model.parts) list += (list.empty() ? "" : ", ") + name;
  return list;
}

double fraction(const json& value, const std::string& source, const std::string& key) {
  if (!value.is_number() || !(value.get<double>() >= 0.0 && value.get<double>() <= 1.0))
    throw key_error(source, key, "expected a fraction in [0, 1], got " + value.dump());
  return value.get<double>();
}

PartGroup parse_group(const json& object, const std::string& source, const std::string& key,
                      const model::BodyModel& model) {
  if (!object.is_object()) throw key_error(source, key, "expected an object, got " + object.dump());
  PartGroup group;
  for (const auto& item : object.items()) {
    const std::string field = key + "." + item.key();
    if (item.key() == "name") {
      if (!item.value().is_string()) throw key_error(source, field, "expected a string, got " + item.value().dump());
      group.name = item.value().get<std::string>();
    } else if (item.key() == "min_coverage") {
      group.min_coverage = fraction(item.value(), source, field);
    } else if (item.key() == "parts") {
      if (!item.value().is_array() || item.value().empty())
        throw key_error(source, field, "expected a non-empty list of part names");
      for (size_t p = 0; p < item.value().size(); ++p) {
        const json& part = item.value()[p];
        const std::string part_key = field + "[" + std::to_string(p) + "]";
        if (!part.is_string()) throw key_error(source, part_key, "expected a part name, got " + part.dump());
        if (!model.parts.count(part.get<std::string>()))
          throw key_error(source, part_key, "'" + part.get<std::string>() + "' is not a part of model " + model.name +
                                                " (known: " + known_parts(model) + ")");
        group.parts.push_back(part.get<std::string>());
      }
    } else {
      throw key_error(source, field, "unknown key (expected one of: min_coverage, name, parts)");
    }
  }
  if (group.name.empty()) throw key_error(source, key + ".name", "missing");
  if (group.parts.empty()) throw key_error(source, key + ".parts", "missing");
  size_t vertices = 0;
  for (const std::string& part : group.parts) vertices += model.parts.at(part).size();
  if (vertices == 0) throw key_error(source, key + ".parts", "these parts have no vertices in model " + model.name);
  return group;
}

std::string format_fraction(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f", value);
  return text;
}

}  // namespace

QualityConfig parse_quality_config(const json& document, const std::string& source, const model::BodyModel& model) {
  if (!document.is_object()) throw file_error(source, "expected a JSON object");
  QualityConfig config;
  config.source = source;
  for (const auto& item : document.items()) {
    if (item.key() == "description") continue;
    if (item.key() == "coverage_radius_mm") {
      if (!item.value().is_number() || !(item.value().get<double>() > 0.0))
        throw key_error(source, item.key(), "expected a distance > 0 (mm), got " + item.value().dump());
      config.coverage_radius = 1e-3 * item.value().get<double>();
    } else if (item.key() == "groups") {
      if (!item.value().is_array()) throw key_error(source, "groups", "expected a list of part groups");
      for (size_t g = 0; g < item.value().size(); ++g)
        config.groups.push_back(parse_group(item.value()[g], source, "groups[" + std::to_string(g) + "]", model));
    } else {
      throw key_error(source, item.key(), "unknown key (expected one of: coverage_radius_mm, description, groups)");
    }
  }
  return config;
}

QualityConfig read_quality_config(const std::string& path, const model::BodyModel& model) {
  json document;
  try {
    document = json::parse(read_file(path));
  } catch (const json::parse_error& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  return parse_quality_config(document, path, model);
}

std::string shipped_quality_config_path() { return std::string(VAREN_SOURCE_DIR) + "/share/configs/quality.json"; }

bool FrameQuality::missing_part() const {
  for (const QualityFlag& flag : flags)
    if (flag.code == "missing_part") return true;
  return false;
}

FrameQuality assess_frame_quality(const model::BodyModel& model, const Eigen::MatrixX3d& vertices,
                                  const model::PointCloud& scan, const QualityConfig& config) {
  if (vertices.rows() != model.num_vertices())
    throw Error("frame quality: the registered mesh has " + std::to_string(vertices.rows()) + " vertices, model " +
                model.name + " has " + std::to_string(model.num_vertices()));
  std::vector<char> covered(static_cast<size_t>(vertices.rows()), 0);
  if (!scan.empty()) {
    std::vector<int> rows;
    std::vector<double> distances;
    ScanIndex(scan.points, Eigen::MatrixX3d()).nearest(vertices, rows, distances);
    for (size_t v = 0; v < distances.size(); ++v) covered[v] = distances[v] <= config.coverage_radius;
  }
  auto coverage_of = [&](const std::vector<int>& ids) {
    int count = 0;
    for (int v : ids) count += covered[static_cast<size_t>(v)];
    return static_cast<double>(count) / static_cast<double>(ids.size());
  };
  FrameQuality quality;
  for (const auto& [name, ids] : model.parts)
    if (!ids.empty()) quality.part_coverage[name] = coverage_of(ids);
  for (const PartGroup& group : config.groups) {
    std::set<int> ids;
    std::string names;
    for (const std::string& part : group.parts) {
      ids.insert(model.parts.at(part).begin(), model.parts.at(part).end());
      names += (names.empty() ? "" : ", ") + part;
    }
    const double coverage = coverage_of(std::vector<int>(ids.begin(), ids.end()));
    quality.group_coverage[group.name] = coverage;
    if (coverage < group.min_coverage)
      quality.flags.push_back({"missing_part", group.name,
                               group.name + ": coverage " + format_fraction(coverage) + " < " +
                                   format_fraction(group.min_coverage) + " (parts " + names + ")"});
  }
  return quality;
}

json frame_quality_json(const FrameQuality& quality) {
  json flags = json::array();
  for (const QualityFlag& flag : quality.flags)
    flags.push_back({{"code", flag.code}, {"group", flag.group}, {"reason", flag.reason}});
  return {{"missing_part", quality.missing_part()},
          {"part_coverage", quality.part_coverage},
          {"group_coverage", quality.group_coverage},
          {"flags", flags}};
}

}  // namespace varen::registration

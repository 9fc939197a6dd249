#include "varen/registration/frame_quality.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <optional>
#include <set>

#include "varen/model/error.h"
#include "varen/model/io/config_names.h"
#include "varen/model/io/json_config.h"
#include "varen/registration/correspondences.h"

namespace varen::registration {
namespace {

using nlohmann::json;

double fraction(const model::JsonField& field) {
  const double x = field.number();
  if (!(x >= 0.0 && x <= 1.0)) throw field.error("expected a fraction in [0, 1], got " + field.value().dump());
  return x;
}

// The group `object` describes; nothing when every part it names is a VAREN part the model
// lacks (config_names.h), since no coverage can be judged for it.
std::optional<PartGroup> parse_group(const model::JsonField& object, const model::BodyModel& model) {
  object.expect_keys({"min_coverage", "name", "parts"});
  PartGroup group;
  group.name = object["name"].text();
  if (group.name.empty()) throw object["name"].error("expected a non-empty name");
  if (object.has("min_coverage")) group.min_coverage = fraction(object["min_coverage"]);
  const model::JsonField parts = object["parts"];
  if (!parts.value().is_array() || parts.value().empty()) throw parts.error("expected a non-empty list of part names");
  for (const model::JsonField& part : parts.elements())
    if (model::config_part(model, part.text(), part.source(), part.path())) group.parts.push_back(part.text());
  if (group.parts.empty()) return std::nullopt;
  size_t vertices = 0;
  for (const std::string& name : group.parts) vertices += model.parts.at(name).size();
  if (vertices == 0) throw parts.error("these parts have no vertices in model " + model.name);
  return group;
}

std::string format_fraction(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f", value);
  return text;
}

}  // namespace

QualityConfig parse_quality_config(const json& document, const std::string& source, const model::BodyModel& model) {
  const model::JsonField root(document, source);
  root.expect_keys({"coverage_radius_mm", "description", "groups"});
  QualityConfig config;
  config.source = source;
  if (root.has("coverage_radius_mm")) {
    const model::JsonField radius = root["coverage_radius_mm"];
    const double x = radius.number();
    if (!(x > 0.0)) throw radius.error("expected a distance > 0 (mm), got " + radius.value().dump());
    config.coverage_radius = 1e-3 * x;
  }
  if (root.has("groups"))
    for (const model::JsonField& object : root["groups"].elements())
      if (std::optional<PartGroup> group = parse_group(object, model)) config.groups.push_back(std::move(*group));
  return config;
}

QualityConfig read_quality_config(const std::string& path, const model::BodyModel& model) {
  return parse_quality_config(model::read_json_file(path), path, model);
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

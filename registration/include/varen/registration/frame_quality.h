#pragma once
// Frame quality flags (paper section 3.2): a registered frame whose scan misses a part the
// training export needs (no head, a whole limb) is flagged "missing_part"; it stays in the output
// but is left out of the training set. Missing ears are allowed: they belong to no group.
//
// Coverage of a set of vertices = the fraction of them with a scan point within
// `coverage_radius`, measured on the registered mesh. The part groups and their thresholds come
// from a JSON config keyed by part NAME (share/configs/quality.json; docs/FORMATS.md "Frame quality"):
//   { "coverage_radius_mm": 10,
//     "groups": [ { "name": "head", "parts": ["Head", "Mouth"], "min_coverage": 0.25 }, ... ] }
// A group is missing when the coverage of the union of its parts' vertices is below min_coverage.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"

namespace varen::registration {

struct PartGroup {
  std::string name;                // e.g. "head", "left_front_leg".
  std::vector<std::string> parts;  // BodyModel::parts names.
  double min_coverage = 0.25;      // Fraction in [0, 1].
};

struct QualityConfig {
  std::string source;             // File it came from (for messages).
  double coverage_radius = 0.01;  // Metres.
  std::vector<PartGroup> groups;
};

// Reads and checks a config for `model`. A VAREN part the model lacks is left out of its group,
// and a group left with no part is dropped (model/io/config_names.h). Throws varen::Error naming
// `path` and the key (e.g. "groups[2].parts[0]") on invalid JSON or a repeated key (json_config.h), an
// unknown key, a part that is neither the model's nor VAREN's (listing the model's), a group
// without vertices, a wrong type, or a value out of range.
QualityConfig read_quality_config(const std::string& path, const model::BodyModel& model);
QualityConfig parse_quality_config(const nlohmann::json& document, const std::string& source,
                                   const model::BodyModel& model);
// share/configs/quality.json in the source tree.
std::string shipped_quality_config_path();

struct QualityFlag {
  std::string code;    // "missing_part".
  std::string group;   // The group that triggered it.
  std::string reason;  // One line for a person, e.g. "head: coverage 0.02 < 0.25 (parts Head, Mouth)".
};

struct FrameQuality {
  std::map<std::string, double> part_coverage;   // Every non-empty part of the model.
  std::map<std::string, double> group_coverage;  // Every group of the config.
  std::vector<QualityFlag> flags;

  // True when a required group is missing: exclude the frame from the training export.
  bool missing_part() const;
};

// Coverage and flags of the registered mesh `vertices` (V x 3, metres, the model's vertex
// numbering) against `scan`. Throws varen::Error when `vertices` does not have the model's V rows.
FrameQuality assess_frame_quality(const model::BodyModel& model, const Eigen::MatrixX3d& vertices,
                                  const model::PointCloud& scan, const QualityConfig& config);

// { "missing_part": bool, "part_coverage": {name: c}, "group_coverage": {name: c},
//   "flags": [ { "code", "group", "reason" } ] }
nlohmann::json frame_quality_json(const FrameQuality& quality);

}  // namespace varen::registration

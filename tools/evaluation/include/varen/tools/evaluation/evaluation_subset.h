#pragma once
// The vertices an evaluation measures: the paper's subset (VAREN section 4), the mesh without
// head, tail, ears, ankles and hooves, where scans are missing or noisy and would dominate the
// averages. The subset is data: part NAMES in a JSON config (share/configs/evaluation.json),
//   { "description": "...", "exclude_parts": ["Head", "Mouth", ...] }
// resolved against the model's parts (BodyModel::parts, keyed by joint name).

#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

struct EvaluationConfig {
  // Parts whose vertices are left out. Exactly these parts: descendants in the kinematic tree are
  // not added, so a config lists every part it means.
  std::vector<std::string> exclude_parts;
  std::string source;  // The file the config came from (for error messages).
};

// share/configs/evaluation.json of the source tree.
std::string default_evaluation_config_path();

// Reads `path`. Throws varen::Error naming the file and the key: missing or unreadable file,
// invalid JSON or a repeated key (json_config.h), an unknown key, `exclude_parts` missing or not an array of strings.
EvaluationConfig read_evaluation_config(const std::string& path);

// Ascending ids of the vertices of `model` that lie in none of the excluded parts (vertices in no
// part are kept); a VAREN part the model lacks excludes nothing (model/io/config_names.h). Throws
// varen::Error naming the config file and the key `exclude_parts[i]` and listing the model's parts
// when a name is neither a part of `model` nor VAREN's, or when nothing is left.
std::vector<int> evaluation_vertices(const model::BodyModel& model, const EvaluationConfig& config);

}  // namespace varen::tools

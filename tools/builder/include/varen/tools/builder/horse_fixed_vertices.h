#pragma once
// The fixed-vertex flag of the default horse (BodyModel::fixed_vertices): vertices the
// model-free refinement must not move, chosen by the recipe's "fixed_vertices" rules.
//
// Meant for skin no scanner sees, e.g. the inside of a mouth (VAREN flags its mouth interior).
// The default recipe has no rule: its muzzle is one closed implicit surface with neither a mouth
// slit nor a mouth interior, so every vertex is on the outside of the horse, where the scan has
// data or the refinement's coupling term falls back to the model.
//
// Recipe key "fixed_vertices": an array of rules, each
//   {"near": [x, y, z], "radius": r, "part": "Mouth"}
// selecting every vertex (full resolution) within `radius` metres of `near` (model frame: x
// forward, y up, the horse's left at -z; evaluated on the final template, after the shape space)
// and, when "part" is given, in that joint's part. The flag is the union of the rules.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

// Ascending, duplicate-free vertex ids of `model` selected by `rules` (the "fixed_vertices"
// array). Needs the model's template and parts. `source` names the recipe in errors. Throws
// varen::Error naming the key for a malformed rule, an unknown part, a non-positive radius, or a
// rule that selects no vertex (a rule that misses the mesh is a recipe mistake, not an empty flag).
std::vector<int> select_fixed_vertices(const model::BodyModel& model, const nlohmann::json& rules,
                                       const std::string& source = "recipe");

}  // namespace varen::tools

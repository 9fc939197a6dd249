#pragma once
// Refinement options from JSON (share/configs/refine.json; docs/FORMATS.md "Refinement config").
// Every key is optional and sets the RefineOptions field of the same name (refine.h), distances in
// millimetres:
//   { "scan_to_mesh_weight": 1, "mesh_to_scan_weight": 1, "arap_weight": 1,
//     "coupling_weight": 0.02, "coupling_weight_no_data": 10,
//     "data_radius_mm": 10, "max_distance_mm": 30, "max_normal_angle_deg": 60, "robust_scale_mm": 5,
//     "outer_iterations": 6, "arap_iterations": 3, "tolerance_mm": 0.01,
//     "coarse_stages": [ { "arap_weight": 30, "max_distance_mm": 80, ... }, ... ],
//     "coarse_stages_above_mm": 4 }
// Each coarse stage is an object of the same keys (no nested stages): the top-level options with
// those keys overridden.

#include <nlohmann/json_fwd.hpp>

#include <string>

#include "varen/registration/refine.h"

namespace varen::registration {

// Starts from `defaults` and overrides the keys present. Throws varen::Error naming `source` and
// the key on an unknown key, a non-number, a negative weight, a distance <= 0 or an iteration count < 1.
RefineOptions parse_refine_options(const nlohmann::json& document, const std::string& source,
                                   const RefineOptions& defaults = {});
// Reads `path` (invalid JSON throws varen::Error naming the file) and parses it as above.
RefineOptions read_refine_options(const std::string& path, const RefineOptions& defaults = {});
// share/configs/refine.json in the source tree.
std::string shipped_refine_config_path();
// share/configs/personal_shape.json in the source tree: the refinement of a prototype into its
// personal shape (personal_shape_fit.h), in the format above.
std::string shipped_personal_shape_config_path();

}  // namespace varen::registration

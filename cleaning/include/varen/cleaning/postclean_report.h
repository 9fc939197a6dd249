#pragma once
// The JSON report of one post-cleaned frame. Lengths in metres, scan frame. Layout:
//   { "input_points", "kept_points", "margin", "max_distance_threshold", "max_point_distance",
//     "inside_boxes", "removed_by_distance" (inside a box but beyond max_point_distance),
//     "max_distance", "farthest_point", "distance_percentiles": {"50", "90", "99"},
//     "flagged", "flag_reason", "seconds",
//     "boxes": [{"name", "points", "center": [x,y,z], "axes": [[x,y,z] x 3, longest first],
//                "half_extents": [a,b,c]}] }

#include <nlohmann/json.hpp>

#include "varen/cleaning/box_postclean.h"

namespace varen::cleaning {

nlohmann::json postclean_report(const PostcleanResult& result, const PostcleanOptions& options);

}  // namespace varen::cleaning

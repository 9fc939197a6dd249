#pragma once
// The JSON report of one post-cleaned frame, the one writer of a PostcleanResult (`varen
// postclean`'s report, the "postclean" object of a batch item's metrics.json). Lengths in
// millimetres, each key ending in `_mm`, in the scan's frame. Layout:
//   { "input_points", "kept_points", "margin_mm", "max_distance_threshold_mm", "max_point_distance_mm" (null: no cut),
//     "inside_boxes", "removed_by_distance" (inside a box but beyond max_point_distance),
//     "max_distance_mm", "farthest_point" (scan index, -1: none), "distance_percentiles_mm": {"50", "90", "99"},
//     "flagged", "flag_reason", "seconds",
//     "boxes": [{"name", "points", "center_mm": [x,y,z], "axes": [[x,y,z] x 3, unit, longest first],
//                "half_extents_mm": [a,b,c]}] }

#include <nlohmann/json.hpp>

#include "varen/cleaning/box_postclean.h"

namespace varen::cleaning {

nlohmann::json postclean_report(const PostcleanResult& result, const PostcleanOptions& options);

}  // namespace varen::cleaning

#pragma once
// The JSON report of one cleaned frame, the one writer of a CleanResult (`varen clean --report`,
// the "clean" object of a batch item's metrics.json): what each step removed, the floor plane,
// the clusters, the warnings and the timings (seconds). Lengths in millimetres, each key ending in
// `_mm`, in the scan's frame. Layout:
//   { "raw_points", "horse_points", "points" (of the cleaned cloud), "seconds",
//     "warnings": [{"name", "message"}],
//     "removed": {"floor", "below_floor", "other_cluster", "handler", "rope", "detached", "prior_mismatch",
//                 "outlier"},
//     "floor": {"found", "reason", "normal", "offset_mm", "noise_sigma_mm", "band_height_mm", "inlier_fraction",
//               "feet_kept", "seconds"},
//     "clusters": {"count", "horse_cluster", "largest": [{"points", "min_mm", "max_mm", "horse_like"}], "seconds"},
//     "handler": {"voxels", "thin_voxels", "bodies", "bridges", "removed_stubs", "removed_detached", "used_prior",
//                 "seconds"},
//     "outliers": {"seconds"}, "resample": {"voxel_size_mm", "occupied_voxels", "seconds"},
//     "normals": {"estimated", "seconds"} }

#include <nlohmann/json.hpp>

#include "varen/cleaning/clean_scan.h"

namespace varen::cleaning {

// `max_clusters` bounds the "largest" list (a noisy frame has thousands of one-voxel clusters).
nlohmann::json clean_report(const CleanResult& result, int max_clusters = 10);

}  // namespace varen::cleaning

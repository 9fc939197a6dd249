#pragma once
// The JSON report of one cleaned frame: what each step removed, the floor plane, the clusters,
// the warnings and the timings (seconds). Lengths in metres. Layout:
//   { "raw_points", "horse_points", "output_points", "seconds", "warnings": [{"key","message"}],
//     "removed": {"floor", "below_floor", "other_cluster", "handler", "rope", "prior_mismatch", "outlier"},
//     "floor": {"found", "reason", "normal", "offset", "noise_sigma", "band_height", "inlier_fraction",
//               "feet_kept", "seconds"},
//     "clusters": {"count", "horse_cluster", "largest": [{"points", "min", "max", "horse_like"}], "seconds"},
//     "handler": {"voxels", "thin_voxels", "bodies", "bridges", "removed_stubs", "used_prior", "seconds"},
//     "outliers": {"seconds"}, "resample": {"voxel_size", "occupied_voxels", "seconds"},
//     "normals": {"estimated", "seconds"} }

#include <nlohmann/json.hpp>

#include "varen/cleaning/clean_scan.h"

namespace varen::cleaning {

// `max_clusters` bounds the "largest" list (a noisy frame has thousands of one-voxel clusters).
nlohmann::json clean_report(const CleanResult& result, int max_clusters = 10);

}  // namespace varen::cleaning

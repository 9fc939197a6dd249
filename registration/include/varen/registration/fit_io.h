#pragma once
// Writing the outputs of a fit or a tracked frame into a folder:
//   <dir>/<stem>.params.json    the parameters (model/params_io.h)
//   <dir>/<stem>.ply            the posed full-resolution mesh
//   <dir>/<stem>.metrics.json   distances in mm, per-stage cost, iterations and seconds:
//     { "scan_to_mesh_mm": {"mean", "median", "p95", "max", "count"}, "mesh_to_scan_mm": {...},
//       "landmark_distance_mm": {"<name>": mm, ...}  (with landmarks only),
//       "stages": [{"name", "initial_cost", "final_cost", "iterations", "seconds"}], "seconds": s }
// Each file is written atomically; the folder is created when missing.

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <vector>

#include "varen/registration/model_fit.h"

namespace varen::registration {

nlohmann::json fit_metrics_json(const FitResult& result);
// {"mean", "median", "p95", "max", "count"} of `stats` (millimetres).
nlohmann::json distance_stats_json(const DistanceStats& stats);

// The files write_fit_outputs(dir, stem, ...) writes, in this order: params, mesh, metrics. Lets a
// command check them against its inputs before it fits.
std::vector<std::string> fit_output_paths(const std::string& dir, const std::string& stem);

// Throws varen::Error naming the file that could not be written.
void write_fit_outputs(const std::string& dir, const std::string& stem, const model::BodyModel& model,
                       const FitResult& result, model::PoseCorrectives correctives = model::PoseCorrectives::Auto);

}  // namespace varen::registration

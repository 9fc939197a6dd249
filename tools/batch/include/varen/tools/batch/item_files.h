#pragma once
// One registered item of a batch run (a prototype or a sequence frame) in its own folder:
//   params.json    the parameters (model/params_io.h)
//   model.ply      the posed full-resolution model mesh (metres)
//   scan.ply       the post-cleaned scan (the horse points of the cleaning inside the boxes around
//                  the registered parts), resampled to the run's scan_points (metres); fewer when
//                  the post-cleaning kept fewer (flagged too_few_points)
//   cleaned.ply    the cleaned scan the fit used, scan_points points (metres): what the frame's
//                  quality and `varen eval` measure, since it holds what the fit missed
//   refined.ply    the refined mesh (tracked frames, and prototypes with a personal shape)
//   personal_shape.npy  the horse's rest-pose displacements (prototypes; model/io/personal_shape_io.h)
//   metrics.json   { "item", "status": "ok" | "failed", "reason", "flags": [{"name", "reason"}],
//                    "run": {"model_crc32", "config_crc32", "threads"},
//                    "inputs": the item's own inputs (item_inputs.h),
//                    "fit": {scan_to_mesh_mm, mesh_to_scan_mm, stages, seconds} (registration/fit_io.h),
//                    "fit_reach": {far_point_mm, points, far_points, far_fraction} (export_screening.h),
//                    "clean": {raw_points, horse_points, points, warnings: [{name, message}]},
//                    "initialisation", "landmarks", "timings": {read, clean, fit, write, total} (seconds) }
// metrics.json is written last: its presence marks the folder complete. A failed item keeps
// only metrics.json (with the reason); its other files are removed.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"
#include "varen/tools/batch/item_inputs.h"

namespace varen::tools {

// The fingerprint of the inputs an output came from; --resume keeps only outputs that match it.
struct RunFingerprint {
  std::string model_crc32;
  std::string config_crc32;
  int threads = 0;  // Ceres threads per fit: the bit-identity of params holds at equal counts.
};

nlohmann::json fingerprint_json(const RunFingerprint& fingerprint);

// Writes params.json, model.ply (`model` posed by `params`), scan.ply, cleaned.ply, refined.ply
// when `refined` is given (V x 3, metres, the model's vertex order) and personal_shape.npy when
// `personal_shape` is (V x 3, metres), each atomically, after removing metrics.json (the folder is
// incomplete until write_item_metrics), stale optional files and left-over temporary files of an
// interrupted run; creates `dir`.
void write_item_files(const std::string& dir, const model::BodyModel& model, const model::Params& params,
                      const model::PointCloud& scan, const model::PointCloud& cleaned,
                      const Eigen::MatrixX3d* refined = nullptr, const Eigen::MatrixX3d* personal_shape = nullptr);
// Writes `metrics` as metrics.json atomically: the last file of a complete item.
void write_item_metrics(const std::string& dir, const nlohmann::json& metrics);

// Records a failure: removes the item's other outputs and writes `metrics` as metrics.json.
void write_item_failure(const std::string& dir, const nlohmann::json& metrics);

// The outputs of an earlier run in `dir`, when they are complete and valid: metrics.json says
// "ok" with the same "run" fingerprint and "inputs" (item_inputs.h), params.json reads for
// `model`, model.ply (and refined.ply when the metrics have "refine") has the model's vertex
// count, cleaned.ply `scan_points` points, scan.ply `scan_points` points (or, flagged
// too_few_points, the post-cleaning's kept_points) and, when the metrics have "personal_shape",
// personal_shape.npy reads for `model`. Otherwise `outputs` is empty and `reason` says why, the
// first of: "missing" (no metrics.json), "incomplete (metrics.json unreadable)", "failed earlier",
// "model, config or threads changed", what inputs_change names, "incomplete (<file> unreadable)"
// (missing, truncated or of another size). Never throws for bad outputs.
struct ItemOutputs {
  nlohmann::json metrics;
  model::Params params;
  std::optional<Eigen::MatrixX3d> personal_shape;
};
struct ItemReuse {
  std::optional<ItemOutputs> outputs;
  std::string reason;  // Empty when `outputs` is set.
};
ItemReuse read_reusable_item_outputs(const std::string& dir, const model::BodyModel& model,
                                     const RunFingerprint& fingerprint, const ItemInputs& inputs, int scan_points);

// metrics.json of `dir` when it parses; std::nullopt otherwise.
std::optional<nlohmann::json> read_item_metrics(const std::string& dir);

}  // namespace varen::tools

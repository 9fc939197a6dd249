#pragma once
// `varen learn evaluate` as one pipeline step: the paper's comparison of pose-dependent deformers
// (section 4, Tables 1 and 2) on the held-out frames of a `varen register` run. Each row is a
// model of the run's topology (the run's model without correctives as the baseline, then learned
// archives); each held-out frame is posed by every row with the frame's params and the horse's
// personal shape, and measured against the frame's scan (cleaned.ply) over the evaluation vertex
// subset with the toolkit's evaluation (tools/evaluation/accuracy.h surface_errors: Chamfer as the
// symmetric mean, mesh-to-scan point to point) and, for simulated data, against the frame's true
// surface (tools/evaluation/surface_distance.h, both ways over the subset): the scan's point
// spacing and noise bound what mesh-to-scan can tell apart, the true surface does not. The
// in-shape table holds the frames of horses trained on, the out-shape table those of the held-out
// horses.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "varen/learning/paired_statistics.h"
#include "varen/learning/training_set.h"
#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/model/mesh.h"
#include "varen/model/point_cloud.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/evaluation/evaluation_subset.h"
#include "varen/tools/evaluation/surface_distance.h"

namespace varen::learning {

// One row of the tables.
struct DeformerRow {
  std::string name;    // "baseline", "smpl", "star", "muscles", ...
  std::string source;  // The model file (for errors and the report).
  model::BodyModel model;
  // The correctives the row poses with: None for the baseline, Auto for a learned archive.
  model::PoseCorrectives correctives = model::PoseCorrectives::Auto;
};

struct DeformerEvaluationOptions {
  HoldoutOptions holdout;  // Must be the one the rows were learned with.
  // The rows compared by the Wilcoxon signed-rank test, when both exist.
  std::string compared_a = "star";
  std::string compared_b = "muscles";
  int threads = 1;  // Frames measured at once.
  // The deformer the data was made with (the simulator's model), when known: every row's rest-pose
  // offsets (training_set.h model_rest_offsets) are then compared with its at each frame's params.
  std::optional<model::BodyModel> reference;
  // The simulator's ground-truth tree (tools/evaluation/ground_truth.h); empty: no true-surface
  // errors. A frame's true mesh is its .mesh.ply, else its .params.json posed by `reference`
  // (the run's model when there is none, which lacks the deformer the data was made with).
  std::string ground_truth_dir;
  tools::SurfaceDistanceOptions surface;  // Sampling of the true surface.
};

// One held-out frame's errors, one entry per row (mm).
struct FrameDeformerErrors {
  std::string horse, sequence, frame;
  FrameRole role = FrameRole::HeldOutFrame;
  std::vector<double> chamfer_mm, mesh_to_scan_mm;
  // With a reference: RMS over the vertices of the reference's offsets, and per row of the row's
  // offsets minus the reference's (mm); empty without one. The normal_ figures take only each
  // offset's component along the rest surface's normal at its vertex: a deformer's tangential
  // offsets slide vertices within the surface, which the registrations' correspondences do along
  // a sequence too, and leave the shape as it is.
  double reference_offsets_rms_mm = 0.0, reference_normal_offsets_rms_mm = 0.0;
  std::vector<double> offset_error_rms_mm, normal_offset_error_rms_mm;
  // With ground truth, per row (mm, over the subset): the mean distance of the row's vertices to
  // the true surface and of the true surface's samples to the row's surface; empty without.
  std::string ground_truth;  // The file used.
  std::vector<double> to_truth_mm, from_truth_mm;
};

struct RowSummary {
  std::string name;
  SampleSummary chamfer_mm, mesh_to_scan_mm;  // Over the table's frames.
  SampleSummary offset_error_rms_mm;          // With a reference; count 0 without.
  SampleSummary normal_offset_error_rms_mm;   // With a reference; count 0 without.
  SampleSummary to_truth_mm, from_truth_mm;   // With ground truth; count 0 without.
  // With a reference: the RMS over the table's frames and vertices of the row's offsets minus the
  // reference's, each centred on its mean over the horse's frames in the table (mm). What the pose
  // changes within a horse, without the static part a learner may fit to the horse's shape error
  // (any function of its betas, or of the quaternions' w, which stay nearly constant within a
  // motion); a horse with one frame in the table adds zero. Empty without a reference.
  std::optional<double> within_horse_offset_error_rms_mm;
};

struct DeformerTable {
  std::string name;  // "in_shape" or "out_shape".
  int frames = 0;
  std::vector<RowSummary> rows;  // In row order.
  // compared_a against compared_b, per measure, when both rows exist and the table has frames.
  std::optional<WilcoxonTest> chamfer_test, mesh_to_scan_test;
  SampleSummary reference_offsets_rms_mm;  // With a reference; count 0 without.
  SampleSummary reference_normal_offsets_rms_mm;
  std::optional<double> reference_within_horse_offsets_rms_mm;  // The reference's offsets, centred the same way.
};

struct DeformerEvaluationResult {
  std::vector<std::string> rows;
  std::vector<FrameDeformerErrors> frames;
  DeformerTable in_shape, out_shape;
  std::string compared_a, compared_b;
  int subset_vertices = 0;
};

// One frame with every row posed as evaluate_deformers poses it: the frame's params and the
// horse's personal shape, each row's correctives.
struct PosedRows {
  model::Params params;                     // The frame's params.json.
  model::PointCloud scan;                   // The frame's scan (metres).
  std::vector<model::TriangleMesh> meshes;  // One per row, in row order (metres, the rows' faces).
};

// Poses `rows` at `frame` with `personal_shape` (V x 3, training_set.h read_horse_personal_shape).
// Throws varen::Error naming the frame's file when its params or scan cannot be read or do not fit
// `run_model`.
PosedRows pose_rows(const TrackedFrame& frame, const model::BodyModel& run_model, const std::vector<DeformerRow>& rows,
                    const Eigen::MatrixX3d& personal_shape);

// Throws varen::Error naming the run folder when it has no held-out frame, naming a row's source
// when its vertex count or joints differ from the run model's, naming a frame's file when it
// cannot be read, and, with a ground-truth folder, naming it when it does not exist and naming
// the true mesh a held-out frame lacks.
DeformerEvaluationResult evaluate_deformers(const tools::BatchOutputs& outputs, const model::BodyModel& run_model,
                                            const std::vector<DeformerRow>& rows, const tools::EvaluationConfig& subset,
                                            const DeformerEvaluationOptions& options);

// The two tables as Markdown (mean and std in mm per row and measure, the test's p-values under
// each table) and as JSON: {"rows", "subset_vertices", "compared": [a, b], "in_shape": TABLE,
// "out_shape": TABLE, "frames": [{"horse", "sequence", "frame", "set", "chamfer_mm": [per row],
// "mesh_to_scan_mm": [per row], "offset_error_rms_mm": [per row] or null,
// "reference_offsets_rms_mm": x or null, "normal_offset_error_rms_mm": [per row] or null,
// "reference_normal_offsets_rms_mm": x or null, "to_truth_mm": [per row] or null,
// "from_truth_mm": [per row] or null, "ground_truth": file or null}]}, TABLE = {"frames", "rows":
// [{"name", "chamfer_mm": {"mean", "std"}, "mesh_to_scan_mm": {"mean", "std"},
// "offset_error_rms_mm": {"mean", "std"} or null, "normal_offset_error_rms_mm": {"mean", "std"} or
// null, "within_horse_offset_error_rms_mm": x or null, "to_truth_mm": {"mean", "std"} or null,
// "from_truth_mm": {"mean", "std"} or null}], "reference_offsets_rms_mm": {"mean", "std"} or null,
// "reference_normal_offsets_rms_mm": {"mean", "std"} or null, "reference_within_horse_offsets_rms_mm":
// x or null, "wilcoxon": null or {"chamfer": TEST, "mesh_to_scan": TEST}}, TEST = {"pairs",
// "w_plus", "z", "p_value"}.
std::string deformer_evaluation_markdown(const DeformerEvaluationResult& result);
nlohmann::json deformer_evaluation_json(const DeformerEvaluationResult& result);

}  // namespace varen::learning

#pragma once
// Accuracy of registrations against their scans and, when known, against the ground truth
// (docs/FORMATS.md "Evaluation outputs"). Every distance is reported in millimetres and measured
// over the evaluation vertex subset (evaluation_subset.h):
//  - mesh-to-scan: each subset vertex of the registration to its nearest scan point;
//  - scan-to-mesh: each scan point to its closest point on the registration's triangles, for the
//    scan points whose closest triangle has all three corners in the subset (points that belong to
//    the excluded head, tail or hooves are not counted);
//  - Chamfer distance: the symmetric mean (mean scan-to-mesh + mean mesh-to-scan) / 2;
//  - vertex error: |registration vertex - ground-truth vertex| over the subset (same topology;
//    registration::vertex_error), for the model fit (model.ply) and the refined mesh
//    (refined.ply) side by side, and again over the subset vertices "where the scan has data":
//    those of the measured mesh with a scan point within the coverage radius, the coverage of
//    registration/frame_quality.h (the refinement's target, <= 3 mm, is judged over these);
//  - surface distance to the truth, both ways, without vertex correspondence (surface_distance.h),
//    for a true mesh of any topology, and the correspondence drift along a sequence
//    (correspondence_drift.h). A true mesh with the model's vertex count is taken as the model's
//    topology and gets the vertex errors too; any other count gets only the surface measures.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/mesh.h"
#include "varen/model/point_cloud.h"
#include "varen/registration/fit_metrics.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/evaluation/evaluation_subset.h"
#include "varen/tools/evaluation/surface_distance.h"

namespace varen::tools {

// Distances are summarised as registration::DistanceStats (mean, median, p95, max in mm, count).
using registration::DistanceStats;

// Per-vertex distance (metres) from every row of `vertices` (V x 3) to its nearest row of
// `scan` (N x 3). Throws varen::Error when the scan is empty.
Eigen::VectorXd nearest_scan_distances(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3d& scan);

struct SurfaceErrors {
  DistanceStats mesh_to_scan;  // Over the subset vertices (mm).
  DistanceStats scan_to_mesh;  // Over the scan points attached to subset triangles (mm).
  double chamfer_mm = 0.0;     // (scan_to_mesh.mean + mesh_to_scan.mean) / 2.
};

// The registration `mesh` (metres, with faces) against `scan` (metres, same frame) over the
// ascending vertex ids `subset`. Throws varen::Error when the mesh has no faces, the scan is
// empty, or a subset id is outside the mesh.
SurfaceErrors surface_errors(const model::TriangleMesh& mesh, const model::PointCloud& scan,
                             const std::vector<int>& subset);

// Ground-truth vertex errors of a frame's model fit and refined mesh (mm), over the subset and
// over its vertices where the scan has data. Both meshes are measured on the same vertices.
struct TruthErrors {
  DistanceStats model_fit;               // model.ply.
  std::optional<DistanceStats> refined;  // refined.ply, when the frame was refined.
  // Subset vertices of the measured mesh (refined.ply when present, else model.ply) with a scan
  // point within EvaluationOptions::coverage_radius; the two statistics below are over them.
  int with_data_vertices = 0;
  DistanceStats model_fit_with_data;
  std::optional<DistanceStats> refined_with_data;
};

// Surface distances of a frame's model fit and refined mesh to its true mesh (any topology).
struct SurfaceTruthErrors {
  int true_vertices = 0;                   // The true mesh's vertex count.
  int true_samples = 0;                    // Samples of the true surface (SurfaceDistanceOptions).
  SurfaceDistance model_fit;               // model.ply.
  std::optional<SurfaceDistance> refined;  // refined.ply, when the frame was refined.
};

// Correspondence drift of a sequence frame (mm) over the subset vertices, each mesh anchored on
// the true surface at the sequence's reference frame: its first ok frame with a true mesh.
struct DriftErrors {
  std::string reference_frame;
  DistanceStats model_fit;               // model.ply, anchored by the reference's model.ply.
  std::optional<DistanceStats> refined;  // refined.ply, anchored by the reference's refined.ply.
};

struct FrameEvaluation {
  std::string horse, sequence, frame;  // As in FrameOutputs (sequence empty for a prototype).
  bool ok = false;                     // Registered and measured; false: `reason` says why.
  std::string reason;
  std::vector<std::string> flags;  // The registration's quality flags (metrics.json).
  std::string mesh_source;         // "refined" or "model": which mesh was measured.
  // The scan measured: "cleaned" (cleaned.ply, what the fit used) or "post-cleaned" (scan.ply, for
  // a tree without cleaned.ply; it flatters a registration that missed part of the horse).
  std::string scan_source;
  SurfaceErrors surface;  // Valid when ok.
  // When ok and the ground truth was found: the measured mesh's vertex error (refined.ply when
  // present), and both meshes' errors side by side.
  std::optional<DistanceStats> vertex_error;
  // Both only when the true mesh has the model's vertex count.
  std::optional<TruthErrors> truth_errors;
  std::optional<SurfaceTruthErrors> surface_truth;  // When ok and the ground truth was found.
  std::optional<DriftErrors> drift;                 // Sequence frames with surface_truth.
  std::string ground_truth;                         // The ground-truth file used, or empty.
};

// Averages over the ok frames of a group (a sequence, the prototypes, the run): the mean of the
// per-frame means and the maximum of the per-frame maxima, in mm.
struct GroupSummary {
  int frames = 0, ok_frames = 0, failed_frames = 0;
  double chamfer_mm = 0.0;
  double mesh_to_scan_mean_mm = 0.0, mesh_to_scan_max_mm = 0.0;
  double scan_to_mesh_mean_mm = 0.0;
  int vertex_error_frames = 0;  // Ok frames with a vertex error; the two fields below cover them.
  double vertex_error_mean_mm = 0.0, vertex_error_max_mm = 0.0;
  // TruthErrors side by side, means of the per-frame means: the model fit over the
  // vertex_error_frames, the refined mesh over the `refined_frames` among them; the "with data"
  // values over the `with_data_frames` (frames with at least one such vertex).
  int refined_frames = 0, with_data_frames = 0;
  double model_vertex_error_mean_mm = 0.0, refined_vertex_error_mean_mm = 0.0;
  double model_with_data_mean_mm = 0.0, refined_with_data_mean_mm = 0.0;
  // SurfaceTruthErrors over the `surface_frames` (ok frames with them), the refined mesh over the
  // `surface_refined_frames` among them. Each STATS is the mean of the per-frame means, medians
  // and p95s and the maximum of the per-frame maxima; its count is the number of frames.
  int surface_frames = 0, surface_refined_frames = 0;
  SurfaceDistance model_surface, refined_surface;
  // DriftErrors the same way, over the `drift_frames` (and `drift_refined_frames`).
  int drift_frames = 0, drift_refined_frames = 0;
  DistanceStats model_drift, refined_drift;
  // The ok frames with the largest and the median mesh-to-scan mean (the lower median for an
  // even count, so two frames give two pictures); empty when no frame is ok.
  std::string worst_frame, median_frame;
};

struct SequenceEvaluation {
  std::string horse, sequence;
  std::vector<FrameEvaluation> frames;
  GroupSummary summary;
};

struct EvaluationResult {
  std::vector<FrameEvaluation> prototypes;    // One per horse with a prototype folder.
  std::vector<SequenceEvaluation> sequences;  // Horse by horse, sequences in name order.
  GroupSummary prototype_summary;
  GroupSummary run;  // Over every sequence frame (prototypes apart).
  std::vector<std::string> excluded_parts;
  int subset_vertices = 0;
  double coverage_radius_mm = 0.0;  // EvaluationOptions::coverage_radius, in mm.
  std::string ground_truth_dir;     // Empty without ground truth.
  std::vector<std::string> notes;   // Ground truth that was not found, batch-tree notes.
};

struct EvaluationOptions {
  // The simulator's ground-truth tree (GT/<horse>/sequences/<seq>/<frame>.mesh.ply or
  // .params.json, GT/<horse>/prototype/scan.mesh.ply or scan.params.json); empty: no vertex errors.
  // A .mesh.ply may have any topology (a foreign horse's): then only the surface measures.
  std::string ground_truth_dir;
  // Sampling of the true surface for the truth-to-registration distance.
  SurfaceDistanceOptions surface;
  // A subset vertex is "where the scan has data" when a scan point lies within this distance
  // (metres) of it: registration::QualityConfig::coverage_radius of the run (the shipped 1 cm
  // suits 20000-point scans; sparser scans need more).
  double coverage_radius = 0.01;
  // Frames measured at once; 0 means every core.
  int threads = 0;
};

// GroupSummary of `frames`.
GroupSummary summarize_frames(const std::vector<FrameEvaluation>& frames);

// Measures every frame of `outputs` against its scan (and its ground truth). A frame that cannot
// be read is recorded as failed with the reason, so is a frame whose true mesh cannot be read
// (missing faces, NaN vertices) or, in a sequence, has another topology than the reference
// frame's. `model` provides the subset's topology and evaluates ground-truth params.json files;
// `config` names the excluded parts. Throws varen::Error for an unknown part name or a
// ground-truth folder that does not exist.
EvaluationResult evaluate_batch_outputs(const BatchOutputs& outputs, const model::BodyModel& model,
                                        const EvaluationConfig& config, const EvaluationOptions& options = {});

}  // namespace varen::tools

#pragma once
// Model-based registration (paper sections 3.1-3.2): a prototype fit of shape and pose to one
// scan, and tracking of a sequence with the shape fixed.
//
// Each stage of the schedule is a loop of `outer_iterations`: pose the model, find the
// correspondences (correspondences.h), weight them (the schedule's robust loss as weights fixed
// within one Ceres solve, schedule.h), then one
// Ceres problem over the parameter blocks of parameter_blocks.h (the stage's free ones vary).
// Units: metres and radians, in the scan's frame.

#include <functional>
#include <string>
#include <vector>

#include "varen/model/point_cloud.h"
#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/schedule.h"

namespace varen::registration {

struct FitOptions {
  // Threads posing the model for the data terms; 0 = every core. Ceres itself runs on one, so
  // the params are bit-identical at any thread count.
  int threads = 0;
  // Pose correctives of the model during the fit (model::EvaluateOptions::correctives).
  model::PoseCorrectives correctives = model::PoseCorrectives::Auto;
  // Prototype fits: align rigidly before the stages (Umeyama on the landmarks when at least 3 are
  // given, else the principal-axes search). Turn off when the initial params are already close.
  bool rigid_initialisation = true;
  // Compute FitResult::metrics at the end (costs a closest-point query per scan point).
  bool compute_metrics = true;
  // Tracking (track_sequence_frame): a frame whose scan-to-mesh MEDIAN exceeds this many mm is
  // taken to have slipped and is fitted again from a rigid re-search (place_rigidly); the result
  // with the lower median is kept. The median, not the mean: leftovers of the handler or the rope
  // in a cleaned frame put the mean at 10-20 mm even when the horse fits. Well-tracked frames sit
  // at 1-2 mm; a frame that slipped by a leg or turned is far above. 0 turns the check off. Needs
  // compute_metrics.
  double slip_scan_to_mesh_mm = 6.0;
};

struct StageReport {
  std::string name;
  double initial_cost = 0.0;  // Ceres cost (half the energy) before the first solve of the stage.
  double final_cost = 0.0;    // After the last solve.
  int iterations = 0;         // Ceres iterations summed over the outer iterations.
  double seconds = 0.0;       // Wall time of the stage.
};

// Distance statistics in millimetres.
struct DistanceStats {
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
  int count = 0;
};

// Mean, median, 95th percentile and max of `metres`, in millimetres (all zero when empty).
DistanceStats distance_stats_mm(std::vector<double> metres);

struct FitMetrics {
  DistanceStats scan_to_mesh;  // Every scan point to the posed full-resolution surface.
  DistanceStats mesh_to_scan;  // Every full-resolution vertex to its nearest scan point.
};

struct FitResult {
  model::Params params;
  std::vector<StageReport> stages;
  FitMetrics metrics;
  double seconds = 0.0;  // Total wall time, initialisation included.
};

// Prototype fit of shape and pose from `initial` (usually Params::zero): rigid initialisation
// (FitOptions), then the stages. The pose prior pulls towards zero. Throws varen::Error when the
// scan is empty or a landmark name is not one of the model's.
FitResult fit_prototype(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                        const Schedule& schedule, const FitOptions& options = {},
                        const model::Params* initial = nullptr);

// One tracking frame: starts from `previous`, keeps its betas, and the pose prior pulls towards
// previous.body_pose. `landmarks` may be empty. No rigid initialisation.
FitResult track_frame(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                      const model::Params& previous, const Schedule& schedule, const FitOptions& options = {});

// One frame of a sequence with its safeguards. `first_frame`: the start is placed rigidly first
// (place_rigidly: the landmarks when >= 3, else a rigid search that includes `previous`'s own
// placement), because a sequence need not put the animal where its prototype scan did. Every
// frame: when the fit slipped (FitOptions::slip_scan_to_mesh_mm) it is fitted again from
// place_rigidly(previous) and the better result kept. Throws like track_frame.
FitResult track_sequence_frame(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                               const model::Params& previous, bool first_frame, const Schedule& schedule,
                               const FitOptions& options = {});

// Tracks frames in order with track_sequence_frame: frame 0 starts from `prototype` (placed
// rigidly), each next frame from the previous solution. `landmarks[i]` are frame i's (empty when absent; the vector may be shorter). `on_frame`
// (optional) sees each result as it is done, e.g. to write it.
std::vector<FitResult> track_sequence(const model::BodyModel& model, const std::vector<model::PointCloud>& frames,
                                      const std::vector<Landmarks>& landmarks, const model::Params& prototype,
                                      const Schedule& schedule, const FitOptions& options = {},
                                      const std::function<void(size_t, const FitResult&)>& on_frame = {});

// The rigid motion taking the model's landmark vertices (posed by `params`) onto `landmarks`
// (Umeyama, no scale), applied to global_orient and transl. Throws varen::Error with fewer than 3.
model::Params align_to_landmarks(const model::BodyModel& model, const model::Params& params, const Landmarks& landmarks);

// Coarse rigid alignment without landmarks: the model's principal axes onto the scan's, trying
// the four proper rotations that flip the body axis and the second axis (so both rolls of the
// body), each refined by rigid ICP (trimmed closest pairs both ways, Umeyama without scale);
// keeps the one whose symmetric mean distance (each distance capped at 10 cm) is smallest.
model::Params align_principal_axes(const model::BodyModel& model, const model::Params& params,
                                   const model::PointCloud& scan);

// A rigid placement of `params` on `scan` when its current one cannot be trusted (the first frame
// of a sequence, a frame that slipped): align_to_landmarks with >= 3 landmarks, else the best of
// the principal-axes candidates and `params` as it is, each refined by rigid ICP. Only
// global_orient and transl change.
model::Params place_rigidly(const model::BodyModel& model, const model::Params& params, const model::PointCloud& scan,
                            const Landmarks& landmarks);

// Scan-to-mesh and mesh-to-scan distances of `params` on the full-resolution mesh.
FitMetrics fit_metrics(const model::BodyModel& model, const model::Params& params, const model::PointCloud& scan,
                       model::PoseCorrectives correctives = model::PoseCorrectives::Auto);
// The same distances for any mesh (`vertices` V x 3, `faces` F x 3), e.g. a refined registration.
FitMetrics surface_metrics(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                           const model::PointCloud& scan);

}  // namespace varen::registration

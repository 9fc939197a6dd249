#pragma once
// The options and the result of a model fit (paper sections 3.1-3.2), shared by the prototype fit
// (prototype_fit.h) and tracking (tracking.h).
//
// Each stage of the schedule is a loop of `outer_iterations`: pose the model, find the
// correspondences (correspondences.h), weight them (the schedule's robust loss as weights fixed
// within one Ceres solve, schedule.h), then one
// Ceres problem over the parameter blocks of parameter_blocks.h (the stage's free ones vary).
// Units: metres and radians, in the scan's frame.

#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/registration/fit_metrics.h"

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
  // Tracking (SequenceFrame::fit): a frame whose scan-to-mesh MEDIAN exceeds this many mm is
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
  int updates = 0;            // Correspondence updates run (Stage::outer_iterations at most).
  double seconds = 0.0;       // Wall time of the stage.
};

struct FitResult {
  model::Params params;
  std::vector<StageReport> stages;
  FitMetrics metrics;
  double seconds = 0.0;  // Total wall time, initialisation included.
  // Tracking: the limbs restarted (limb_restarts.h), by joint name, and whether a restart's fit
  // was kept.
  std::vector<std::string> restarted_limbs;
  bool restart_kept = false;
};

}  // namespace varen::registration

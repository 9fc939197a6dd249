#pragma once
// The stages of a model fit (model_fit.h), shared by fit_prototype and track_frame, which differ
// only in where they start, the pose prior's target and whether the shape may change.

#include <Eigen/Core>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"
#include "varen/model/stopwatch.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/model_fit.h"
#include "varen/registration/schedule.h"

namespace varen::registration {

// Everything one fit needs across stages.
struct FitContext {
  const model::BodyModel& model;
  const model::PointCloud& scan;
  const ScanIndex& scan_index;
  const Landmarks& landmarks;
  const Schedule& schedule;
  const FitOptions& options;
  Eigen::MatrixX3d reference_pose;  // (J-1) x 3 pose prior target.
  bool shape_fixed = false;
  std::vector<std::vector<int>> dependencies;  // model::vertex_joint_dependencies for the fit's correctives.
};

// Runs the schedule's stages from `start` and, when FitOptions::compute_metrics, the metrics;
// FitResult::seconds is `started`'s time at the end, so it includes the caller's initialisation.
FitResult run_stages(const FitContext& fit, const model::Params& start, const model::Stopwatch& started);

// Throws varen::Error when a landmark name is not one of the model's.
void check_landmarks(const model::BodyModel& model, const Landmarks& landmarks);

}  // namespace varen::registration

#pragma once
// SMPL's pose blend shapes (posedirs, 3V x 9(J-1) over the rotation features vec(R_k - I);
// deformation_features.h) learned from rest-pose offset targets (training_set.h) by one dense
// ridge regression: posedirs = cross (gram + ridge I)^-1, minimising
//   1/N sum_t |y_t - posedirs f_t|^2 + ridge |posedirs|^2.
// The paper's L1 on the blend shapes is replaced by this ridge (closed form, and the penalty the
// learned archive is judged with in docs/BENCHMARKS.md).

#include <Eigen/Core>

#include "varen/learning/deformation_statistics.h"

namespace varen::learning {

struct PoseBlendShapeLearningOptions {
  // Ridge on every posedirs entry, relative to the per-frame data term.
  double ridge = 1e-6;
};

struct PoseBlendShapeLearningResult {
  Eigen::MatrixXd posedirs;  // (3V) x 9(J-1), vertex-major rows.
  // Root mean square of the per-vertex residual length over vertices and frames (mm), with the
  // learned blend shapes and without any.
  double training_rms_mm = 0.0;
  double training_target_rms_mm = 0.0;
};

// Throws varen::Error when `statistics` has no frame, its target size is not a multiple of 3, or
// the ridge is negative.
PoseBlendShapeLearningResult learn_pose_blend_shapes(const DeformationStatistics& statistics,
                                                     const PoseBlendShapeLearningOptions& options);

}  // namespace varen::learning

#pragma once
// The pose-and-shape features the pose-dependent deformers are linear in, computed exactly as the
// model's evaluation computes them (model/evaluate.h), so a deformer learned on them poses the
// same in every command.

#include <Eigen/Core>

#include "varen/model/body_model.h"

namespace varen::learning {

// The muscle deformer's b (body_model.h MuscleDeformer): P = 4 (J - 1) + 2 entries, the unit
// quaternion (w, x, y, z) of each non-root joint's body_pose rotation, then betas[0] and betas[1]
// (zero when `params` has fewer betas). Throws varen::Error when body_pose is not (J-1) x 3.
Eigen::VectorXd muscle_features(const model::Params& params, int num_joints);

// SMPL's pose feature: 9 (J - 1) entries, vec(R_k - I) of each non-root joint k, row-major.
// Throws varen::Error when body_pose is not (J-1) x 3.
Eigen::VectorXd pose_blend_features(const model::Params& params, int num_joints);

}  // namespace varen::learning

#pragma once
// The muscle deformer's offsets dv written out from FORMATS.md section 2 (b = quaternions of
// joints 1.. then betas 0, 1; beta_m,i = (A o W_m)_i o b; dv[I_i] = D_i beta_m,i), independent of
// the evaluator's implementation, for tests that check what a deformer does.

#include <Eigen/Core>

#include "varen/model/body_model.h"

namespace varen::testing {

// V x 3 offsets (metres) of `model`'s muscle deformer at `body_pose` ((J-1) x 3 axis-angle) and
// betas 0 and 1 (`beta0`, `beta1`). The model must have a muscle deformer.
Eigen::MatrixX3d muscle_offsets(const model::BodyModel& model, const Eigen::MatrixX3d& body_pose, double beta0 = 0.0,
                                double beta1 = 0.0);

}  // namespace varen::testing

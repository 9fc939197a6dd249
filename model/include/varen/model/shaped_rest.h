#pragma once
// The rest-pose shape of one horse, computed once for fixed betas.
//
// Everything before posing depends on the betas alone: the shaped vertices
// v_template + shapedirs * betas (+ the model's personal shape) and the rest joints regressed
// from them. A fit that holds the betas (tracking a sequence) evaluates the model
// thousands of times at the same betas; passing a ShapedRest through
// EvaluateOptions::shaped_rest makes each evaluation start from these instead of recomputing
// them per call and per vertex subset.
//
// Thrown: varen::Error when `betas` has more entries than the model or a non-finite entry.

#include <Eigen/Core>

#include "varen/model/body_model.h"

namespace varen::model {

struct ShapedRest {
  // All B betas of the model these were computed for (shorter inputs zero-padded, as Params).
  Eigen::VectorXd betas;
  // V x 3 rest vertices (metres): v_template + shapedirs * betas + personal_shape.
  Eigen::MatrixX3d vertices;
  // J x 3 rest joints (metres): J_regressor * vertices, exactly as evaluate() regresses them.
  Eigen::MatrixX3d joints;
};

// The rest shape of `model` at `betas` (at most B entries; missing ones are 0).
ShapedRest shaped_rest(const BodyModel& model, const Eigen::VectorXd& betas);

}  // namespace varen::model

#pragma once
// The personal shape of a horse from its prototype fit (model/personal_shape.h): the prototype
// mesh is refined model-free towards its scan (refine.h, in coarse-to-fine stages so that a
// model fit centimetres away converges instead of folding), and the refined surface is carried
// back to the rest pose by inverting each vertex's skinning. Tracking then keeps betas and D
// fixed, so a horse the shape space cannot reach is tracked with its own shape.

#include <Eigen/Core>

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"
#include "varen/registration/refine.h"

namespace varen::registration {

struct PersonalShapeResult {
  Eigen::MatrixX3d displacements;  // D: V x 3 rest-pose displacements (metres, the model's frame).
  RefineResult refinement;         // The refinement of the prototype the displacements come from.
};

// Refines the mesh of `params` (the prototype fit of `scan`) with `options` and returns its rest
// displacements. Throws varen::Error as refine_registration does.
PersonalShapeResult fit_personal_shape(const model::BodyModel& model, const model::Params& params,
                                       const model::PointCloud& scan, const RefineOptions& options);

}  // namespace varen::registration

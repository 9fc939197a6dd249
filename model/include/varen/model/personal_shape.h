#pragma once
// A personal shape: one horse's rest-pose vertex displacements D (V x 3, metres, the model's
// vertex order), kept next to its betas when the shape space cannot reach the horse (SMPL+D):
//
//   v = LBS(v_template + shapedirs * betas + D + correctives(pose, betas))
//
// with the joints regressed from v_template + shapedirs * betas + D: the horse's own surface
// carries its skeleton, as any template given to an SMPL-family model does. D of a horse the
// shape space cannot reach moves parts of the surface by centimetres (a tail by 10 cm); joints
// left where the betas put them would bend that surface about points outside it
// (docs/BENCHMARKS.md, "Personal shapes and tracking on foreign horses"). The muscle deformer
// reads pose and betas only, so it is unchanged.

#include <Eigen/Core>
#include <string>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"

namespace varen::model {

// `model` with BodyModel::personal_shape set to `displacements` (V x 3, metres): every evaluation,
// Jacobian and fit of the result is of the personal shape. Throws varen::Error naming `source`
// when the displacements are not V x 3 or hold a NaN or infinite value.
BodyModel with_personal_shape(const BodyModel& model, const Eigen::MatrixX3d& displacements,
                              const std::string& source = "personal shape");

// The rest-pose displacements D that carry the mesh of `params` onto `posed` (V x 3, metres, the
// scan's frame), so that with_personal_shape(model, D) evaluated at `params` is `posed` (to
// rounding): each vertex's offset from the model mesh mapped back through the inverse of the
// linear part of its blended skinning transform, sum_j w_vj R_j, with the shift of the joints
// that D itself causes solved for exactly (one 3J x 3J linear system; the mesh is affine in D).
// `model` must have no personal shape of its own. Throws varen::Error when `posed` is not V x 3
// or not finite, when `model` has a personal shape, when `params` do not fit the model
// (evaluate's checks), or when that system is singular (no unique D).
Eigen::MatrixX3d rest_displacements(const BodyModel& model, const Params& params, const Eigen::MatrixX3d& posed,
                                    PoseCorrectives correctives = PoseCorrectives::Auto);

// The rest-pose offsets U that carry the mesh of `params` onto `posed` (V x 3, metres) with the
// model's joints held where they are: posed = LBS(v_shaped + correctives + U) with the joints of
// `model` (its personal shape included, if any). What a pose-dependent deformer would have to
// add in the rest pose to explain a registered frame; unlike rest_displacements, U moves no
// joint, as correctives do not. Throws varen::Error when `posed` is not V x 3 or not finite, or
// when `params` do not fit the model (evaluate's checks).
Eigen::MatrixX3d rest_pose_offsets(const BodyModel& model, const Params& params, const Eigen::MatrixX3d& posed,
                                   PoseCorrectives correctives = PoseCorrectives::Auto);

}  // namespace varen::model

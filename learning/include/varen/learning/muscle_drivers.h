#pragma once
// Which body part drives each muscle of a VAREN muscle deformer at one pose: the last column of
// the VAREN paper's Fig. 9, where every muscle takes the colour of the part that contributes most
// to its deformation. The paper takes the argmax over body parts of |beta_m| (Eq. 5); here each
// part's contribution is measured where it lands, as the offset its quaternion block makes
// through the muscle's decoder, relative to the rest pose. That needs no common scale between the
// decoders' columns, and a part's constant contribution (the w feature near 1 at any pose) is
// not counted as driving the muscle.

#include <Eigen/Core>

#include "varen/model/body_model.h"

namespace varen::learning {

// Per muscle i of `deformer` at features `b` (deformation_features.h muscle_features, P = 4 (J - 1)
// + 2 entries): the joint k in 1..J-1 whose block moves the muscle's vertices most,
// argmax_k || D_i[:, 4(k-1) .. 4k) (M_i o (b - b_rest))[4(k-1) .. 4k) || with M = A o W_m and
// b_rest = b with every quaternion at the identity (1, 0, 0, 0); -1 when no block moves the
// muscle (the rest pose, a muscle without vertices). M entries. Throws varen::Error when `b` does
// not have the deformer's P entries.
Eigen::VectorXi muscle_driving_joints(const model::MuscleDeformer& deformer, const Eigen::VectorXd& b);

// Per vertex of `model` at the pose of `params`: the driving joint (muscle_driving_joints) of the
// muscle that moves the vertex most there, -1 for a vertex no muscle moves. V entries. Throws
// varen::Error when the model has no muscle deformer or `params` does not fit it.
Eigen::VectorXi muscle_driver_labels(const model::BodyModel& model, const model::Params& params);

// The body part of every vertex as a joint index, for colouring: the joint of the model's part
// (model.parts) that holds the vertex when its name is a joint's, else the joint with the vertex's
// largest skinning weight. V entries.
Eigen::VectorXi vertex_part_joints(const model::BodyModel& model);

}  // namespace varen::learning

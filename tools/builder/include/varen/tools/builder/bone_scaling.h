#pragma once
// Per-bone scaling of a rigged template: each joint's body part is stretched along its bone and
// thickened across it, the skeleton follows, and the skinning weights blend the per-part affine
// maps so the surface stays smooth and in correspondence with the template. This is how the
// default horse's prototypes (pony to draft, fine to heavy) are made from one rig.
//
// Frames: the model frame (metres). Each joint j has a bone frame, columns
//   along  from joint j towards its main child (the child heading the largest subtree), or, for a
//          leaf or a tie (Head: Mouth and two ears), towards the centroid of the vertices it dominates;
//   depth  along x width (for the horse: up for the trunk and the neck, forward for the legs);
//   width  the model's lateral axis z made perpendicular to `along`.

#include <Eigen/Core>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

// J bone frames for `rig` with its joints at `joints` (J x 3); entry j is a rotation whose
// columns are (along, depth, width) of joint j. Throws varen::Error when `joints` has the
// wrong size or the rig has no skinning weights.
std::vector<Eigen::Matrix3d> bone_frames(const model::BodyModel& rig, const Eigen::MatrixX3d& joints);

// The main child of every joint (the child heading the largest subtree, -1 for leaves and ties).
std::vector<int> main_children(const std::vector<int>& parents);

struct ScaledBones {
  Eigen::MatrixX3d vertices;  // V x 3 deformed template.
  Eigen::MatrixX3d joints;    // J x 3 deformed skeleton.
};

// Deforms the template of `rig`. `scales` is J x 3: the factors (along, depth, width) of each
// joint's part in its bone frame (1 1 1 leaves it alone). Part j maps by the affine map
//   T_j(x) = J'_j + F_j diag(scales_j) F_j^T (x - J_j),
// joints are placed root first by J'_c = T_parent(c)(J_c), so every child stays attached where
// its parent's scaled part puts it, and vertex v moves to sum_j lbs_weights(v, j) T_j(v).
// Throws varen::Error when `scales` is not J x 3 or holds a non-positive or non-finite factor.
ScaledBones scale_bones(const model::BodyModel& rig, const Eigen::MatrixX3d& scales);

}  // namespace varen::tools

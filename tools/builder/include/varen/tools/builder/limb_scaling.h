#pragma once
// Limb-scaling shape directions (paper section 3.1, "Additional Shape Deformations", Eq. 2):
// one extra column of shapedirs that scales a set of body parts (the ears, one leg, the tail)
// while keeping them attached to the rest of the body.
//
// Eq. 2 adds B_j = s_j v_{j,c}: the template coordinates c of part j's vertices times s_j, i.e. a
// scaling about the origin that would also carry the part away from its joint. The paper's
// iterative procedure then shifts each part back: walking the kinematic tree from the root, with
// J0 the template joints, J the joints of the scaled template and J_s the cumulative joint shifts
// (initially zero),
//   d(k) = J_s(k) + J0(k) - J(k)                 (added to part k's vertices)
//   J_s(c) = d(k) + S_k J0(c) - J0(c)            (for every child c of k)
// where S_k = I + s_j diag(axes) for a scaled part and I otherwise. J(k) = S_k J0(k) is the
// joint of part k's own scaled geometry; S_k J0(c) carries the child's attachment with the scaled
// parent, so every part is scaled about its own (moved) joint and the chain stays connected.
// A vertex moves by the skinning-weighted mix of its parts' maps,
//   B_j(v) = sum_k lbs_weights(v, k) ((S_k - I) v + d(k)),
// so only vertices skinned to the scaled parts or to parts hanging below them move, and the
// seam to the unscaled body is as smooth as the weights.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

struct LimbScaling {
  std::string name;                 // e.g. "ears", "left_front_leg".
  std::vector<std::string> joints;  // Parts scaled together (joint names).
  double scale = 0.1;               // s_j of Eq. 2: relative scaling per unit beta.
  // 1 for each model axis (x, y, z) that is scaled, 0 otherwise: the paper scales the ears on
  // all axes and the legs and tail on the vertical axis only (y for the default horse).
  Eigen::Vector3d axes = Eigen::Vector3d(0.0, 1.0, 0.0);
};

// The (3V) shape direction of `limb` for `model` (vertex-major, unit beta = `limb.scale`),
// computed on model.v_template with joints J0 = J_regressor v_template. Throws varen::Error naming
// the limb when a joint name is unknown or the list is empty.
Eigen::VectorXd limb_scaling_direction(const model::BodyModel& model, const LimbScaling& limb);

}  // namespace varen::tools

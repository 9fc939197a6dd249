#pragma once
// Which joint rotations each posed vertex depends on: the structural zeros of the model
// Jacobian's rotation columns (evaluate.h, ParameterLayout). A fit that groups its residuals by
// these sets gives Ceres a block-sparse Jacobian instead of a dense one.
//
// Vertex v depends on the axis-angle of joint k when
//  - k is joint j or an ancestor of j for a joint j that skins v (lbs_weights(v, j) != 0): rotating
//    k moves j's frame; or
//  - the correctives read joint k at v: the muscle holding v has a nonzero A o W_m entry among
//    k's four quaternion features (PoseCorrectives::Muscles), or a posedirs row of v has a nonzero
//    entry among k's nine features (PoseCorrectives::PoseBlendShapes).
// Every vertex depends on joint 0 (global_orient, the root of every chain), on transl and on the
// betas; those are not listed. For every other joint the derivative is exactly zero, and the
// posed vertex does not change (bit for bit) when that joint's axis-angle does.

#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"

namespace varen::model {

// For every vertex of the full mesh (V entries) the ascending joint indices in [0, J) it depends
// on with `correctives` (Auto resolved as evaluate() does; throws varen::Error like
// resolve_correctives when the model lacks the requested correctives). Joint 0 is always listed.
std::vector<std::vector<int>> vertex_joint_dependencies(const BodyModel& model, PoseCorrectives correctives);

}  // namespace varen::model

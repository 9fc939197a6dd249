#pragma once
// An hSMAL-layout copy of a VAREN-named model, for tests of models that lack some of VAREN's
// names: hSMAL's 36 joints are VAREN's without the two scapulae (paper section 3.3), and hSMAL has
// no muscle deformer. Written as one SMPL-family pickle (official_model_writer.h), as hSMAL ships.

#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::testing {

// `model` without the joints `removed` (names of non-root joints): each one's skinning weights go
// to its parent, its part's vertices join its parent's part, its children hang from its parent
// and its regressor row is dropped. The pose correctives (muscle deformer and labels, pose blend
// shapes) are dropped too, since they are features of the removed joints' rotations. The rest
// surface is unchanged, and so is every other joint's rest position. Throws varen::Error
// for a name that is not a non-root joint of `model`.
model::BodyModel without_joints(const model::BodyModel& model, const std::vector<std::string>& removed);

// without_joints(model, {"LScapula", "RScapula"}): 36 joints, hSMAL's.
model::BodyModel hsmal_layout(const model::BodyModel& model);

}  // namespace varen::testing

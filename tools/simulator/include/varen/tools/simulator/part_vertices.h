#pragma once
// Body parts chosen by name, for leaving parts out of a simulated scan.

#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

// Sorted, unique vertex ids of the parts `names` and of every part whose joint descends from one
// of them in the kinematic tree ("Head" also takes Mouth, LEar and REar; "LFLeg1" the whole
// front left limb). Parts are BodyModel::parts keyed by joint name. Throws varen::Error naming
// the part and listing the known ones when a name is not a part of `model`.
std::vector<int> part_vertices(const model::BodyModel& model, const std::vector<std::string>& names);

}  // namespace varen::tools

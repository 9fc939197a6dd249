#pragma once
// Joint and part names in configs meet models that lack some of them.
//
// The shipped configs (share/configs/*.json) name joints and parts as VAREN does ("Tail1",
// "LScapula", ...; parts are keyed by joint name). Other SMPL-family layouts lack some of those
// names: hSMAL has no scapulae, a pickle without `parts` names its joints "joint_0", "joint_1", ...
// So a config entry naming a VAREN name the model lacks is skipped, and reported once per config
// file, model and name on stderr:
//   warning: share/configs/tracking.json: key 'joint_prior_weights.LScapula': model 'HSMAL' has no
//   joint 'LScapula'; skipped
// A name that is neither the model's nor VAREN's is a mistake in the config and throws.
// VAREN's names are share/configs/model_conventions.json "varen_names" (docs/FORMATS.md "Model
// conventions"), read once per process. Landmark names in landmark files follow the same rule,
// with the landmarks of share/configs/landmarks.json for VAREN's.

#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::model {

// Whether `name` is one of VAREN's joint and part names. Throws varen::Error naming the
// conventions file when it cannot be read.
bool is_varen_name(const std::string& name);

// VAREN's joint names that `model` has no joint for, and VAREN's part names it has no part for,
// in VAREN's order: what the configs will skip on this model (`varen model info`).
std::vector<std::string> missing_varen_joints(const BodyModel& model);
std::vector<std::string> missing_varen_parts(const BodyModel& model);

// The index of joint `name` in `model` for the config entry at `key` of file `source`; -1 when
// the model lacks it and it is a VAREN name (reported once, see above). Throws varen::Error
// naming `source` and `key`, and listing the model's joints, for any other name the model lacks.
int config_joint(const BodyModel& model, const std::string& name, const std::string& source, const std::string& key);

// The vertex ids of part `name` of `model` for the config entry at `key` of `source`; nullptr
// when the model lacks it and it is a VAREN name (reported once). Throws varen::Error naming
// `source` and `key`, and listing the model's parts, for any other name the model lacks.
const std::vector<int>* config_part(const BodyModel& model, const std::string& name, const std::string& source,
                                    const std::string& key);

// Of `names` (parts of the config entry at `key` of `source`), those `model` has, in order;
// the VAREN names it lacks are reported once and left out, and any other missing name throws
// as config_part does.
std::vector<std::string> config_parts(const BodyModel& model, const std::vector<std::string>& names,
                                      const std::string& source, const std::string& key);

// Whether `model` has landmark `name`, for the entry at `key` of `source` (a landmark file):
// false when it lacks it but share/configs/landmarks.json defines it (a rule the model cannot
// apply: hSMAL's withers needs the scapulae), reported once per model and name. Throws
// varen::Error naming `source` and `key`, and listing the model's landmarks, for any other name.
bool config_landmark(const BodyModel& model, const std::string& name, const std::string& source,
                     const std::string& key);

}  // namespace varen::model

#pragma once
// Model parameters as JSON, with smplx's names (schema: docs/FORMATS.md "Parameters"):
//   { "model": "VAREN",
//     "betas": [b0, b1, ...],                  up to B numbers; missing trailing ones are zero
//     "global_orient": [x, y, z],              root axis-angle (radians)
//     "transl": [x, y, z],                     root translation (metres)
//     "body_pose": [[x, y, z], ...],           J-1 axis-angles of joints 1..J-1, or 3(J-1) numbers
//     "joint_names": ["Spine", ...] }          names of joints 1..J-1 (checked when present)

#include <string>

#include "varen/model/body_model.h"

namespace varen::model {

// Files hold the parameters in the model's OWN frame (the frame of its file, before prepare_model
// rotated it; model_frame.h), so they work with the official code as they are; `Params` in memory
// are in the canonical frame. For a model in the canonical frame the two are the same numbers.

// Reads parameters for `model`. Absent keys among betas, global_orient, transl and body_pose are
// zero. Each value may also be wrapped in a batch of one ([[...]]), as smplx tensors dump.
// Throws varen::Error naming the file and the key: invalid JSON or a repeated key (json_config.h), an unknown key, a
// "model" other than model.name, a wrong count, a non-number or non-finite number, more betas than the model has, or
// joint_names that differ from the model's (the first mismatch is named).
Params read_params(const std::string& path, const BodyModel& model);

// Writes `params` for `model` atomically, with every key above (betas as given, body_pose one
// joint per line). Throws varen::Error when the params do not fit the model or are not finite.
void write_params(const std::string& path, const Params& params, const BodyModel& model);

}  // namespace varen::model

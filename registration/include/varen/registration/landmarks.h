#pragma once
// Manual landmark annotations (FORMATS.md section 5): model landmark name -> 3D point.
//
// Two JSON layouts are read:
//   one scan:      { "units": "m",  "landmarks": { "tail_tip": [x, y, z], ... } }
//   one sequence:  { "units": "mm", "frames": { "<frame stem>": { "lear_tip": [x, y, z], ... }, ... } }
// "units" is "m" or "mm" (default "m"); points are converted to metres on read.

#include <Eigen/Core>
#include <map>
#include <string>

#include "varen/model/body_model.h"

namespace varen::registration {

using Landmarks = std::map<std::string, Eigen::Vector3d>;  // Name -> point (metres).

// Reads a one-scan landmark file. When `model` is given, every name must be one of its landmarks.
// Throws varen::Error naming the file and the key on: a missing file, invalid JSON or a repeated key (json_config.h),
// an unknown unit or landmark name, a coordinate list that is not three finite numbers.
Landmarks read_landmarks(const std::string& path, const model::BodyModel* model = nullptr);

// Reads a per-sequence landmark file: frame stem -> landmarks. Same checks as read_landmarks.
std::map<std::string, Landmarks> read_sequence_landmarks(const std::string& path,
                                                         const model::BodyModel* model = nullptr);

// Writes a one-scan landmark file in metres (temporary name, then rename).
void write_landmarks(const std::string& path, const Landmarks& landmarks);

// Writes a per-sequence landmark file (frame stem -> landmarks) in metres, atomically.
void write_sequence_landmarks(const std::string& path, const std::map<std::string, Landmarks>& frames);

}  // namespace varen::registration

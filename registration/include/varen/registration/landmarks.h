#pragma once
// Manual landmark annotations (FORMATS.md section 5): model landmark name -> 3D point.
//
// Two JSON layouts are read:
//   one scan:      { "units": "m",  "landmarks": { "tail_tip": [x, y, z], ... } }
//   one sequence:  { "units": "mm", "frames": { "<frame stem>": { "lear_tip": [x, y, z], ... }, ... } }
// "units" is "m" or "mm" (default "m"); points are converted to metres on read.

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "varen/model/body_model.h"

namespace varen::registration {

using Landmarks = std::map<std::string, Eigen::Vector3d>;  // Name -> point (metres).

// Reads a one-scan landmark file. When `model` is given, every name must be one of its landmarks,
// except a landmark of share/configs/landmarks.json the model cannot place, which is left out and
// reported once (model/io/config_names.h).
// Throws varen::Error naming the file and the key on: a missing file, invalid JSON or a repeated key (json_config.h),
// an unknown unit or landmark name, a coordinate list that is not three finite numbers.
Landmarks read_landmarks(const std::string& path, const model::BodyModel* model = nullptr);

// Reads a per-sequence landmark file: frame stem -> landmarks. Same checks as read_landmarks.
std::map<std::string, Landmarks> read_sequence_landmarks(const std::string& path,
                                                         const model::BodyModel* model = nullptr);

// Parses a one-scan landmark document already in memory (a request body, say) with read_landmarks'
// checks; `source` names it in errors ("<source>: key 'landmarks.nose': ...").
Landmarks parse_landmarks(const nlohmann::json& document, const std::string& source,
                          const model::BodyModel* model = nullptr);

// The unit a landmark file is written in: "units" "m" or "mm". Points are metres in memory either way.
enum class LandmarkUnits { Metres, Millimetres };

// Writes a one-scan landmark file (temporary name, then rename).
void write_landmarks(const std::string& path, const Landmarks& landmarks, LandmarkUnits units = LandmarkUnits::Metres);

// Writes a per-sequence landmark file (frame stem -> landmarks) in metres, atomically.
void write_sequence_landmarks(const std::string& path, const std::map<std::string, Landmarks>& frames);

// Sets frame `stem`'s entry of the per-sequence landmark file at `path` to `landmarks`, atomically,
// leaving the file's unit and every other entry as they were (the same numbers, so a resumed
// `varen register` sees no change to those frames); a missing file is created in `units`. Throws
// what read_sequence_landmarks throws for an existing file that does not read.
void set_sequence_frame_landmarks(const std::string& path, const std::string& stem, const Landmarks& landmarks,
                                  LandmarkUnits units, const model::BodyModel* model = nullptr);

}  // namespace varen::registration

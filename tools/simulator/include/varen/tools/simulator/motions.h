#pragma once
// Smooth keyframed motions keyed by joint NAME (share/configs/motions.json), so one file serves
// VAREN and the default horse.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

struct MotionKeyframe {
  double phase = 0.0;                           // In [0, 1], increasing along the list.
  std::map<std::string, Eigen::Vector3d> pose;  // Joint name -> axis-angle (radians); absent = rest.
};

struct Motion {
  std::string name;
  // The phase runs 0..1 this many times over a sequence.
  double cycles = 1.0;
  std::vector<MotionKeyframe> keyframes;  // At least one; the first at phase 0, the last at phase 1.
};

using MotionLibrary = std::map<std::string, Motion>;

// Reads a motions file. Throws varen::Error naming the file and the key: invalid JSON or a repeated key
// (json_config.h), an unknown key, a motion without keyframes, phases not increasing from 0 to 1, a rotation that is
// not three finite numbers.
MotionLibrary read_motions(const std::string& path);

// share/configs/motions.json of the source tree ($VAREN_MOTIONS overrides it).
std::string default_motions_path();

// The body_pose ((J-1) x 3 axis-angles) of `motion` at frame `frame` of `frames`. Throws
// varen::Error when a joint name of the motion is not a joint of `model` (or is the root).
Eigen::MatrixX3d motion_body_pose(const Motion& motion, const model::BodyModel& model, int frame, int frames);

// The same at a phase in [0, 1] (one cycle).
Eigen::MatrixX3d motion_body_pose_at(const Motion& motion, const model::BodyModel& model, double phase);

}  // namespace varen::tools

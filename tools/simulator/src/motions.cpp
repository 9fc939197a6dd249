#include "varen/tools/simulator/motions.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "varen/model/io/atomic_file.h"
#include "varen/model/error.h"
#include "varen/model/rotation.h"

namespace varen::tools {
namespace {

// Eigen's conversion rather than model::quaternion_wxyz: the two differ in the last bits, and the
// simulated captures (the example data) are made from these keyframe blends.
Eigen::Quaterniond quaternion(const Eigen::Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle));
}

Eigen::Vector3d rotation_at(const MotionKeyframe& keyframe, const std::string& joint) {
  const auto it = keyframe.pose.find(joint);
  return it == keyframe.pose.end() ? Eigen::Vector3d::Zero() : it->second;
}

}  // namespace

MotionLibrary read_motions(const std::string& path) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& error) {
    throw file_error(path, std::string("invalid JSON: ") + error.what());
  }
  if (!json.contains("motions") || !json["motions"].is_object()) {
    throw key_error(path, "motions", "expected an object of motion name -> {cycles, keyframes}");
  }
  MotionLibrary library;
  for (const auto& [name, entry] : json["motions"].items()) {
    const std::string key = "motions." + name;
    Motion motion;
    motion.name = name;
    if (entry.contains("cycles")) {
      if (!entry["cycles"].is_number() || !(entry["cycles"].get<double>() > 0)) {
        throw key_error(path, key + ".cycles", "expected a positive number");
      }
      motion.cycles = entry["cycles"].get<double>();
    }
    if (!entry.contains("keyframes") || !entry["keyframes"].is_array() || entry["keyframes"].empty()) {
      throw key_error(path, key + ".keyframes", "expected a non-empty list of {phase, pose}");
    }
    for (std::size_t k = 0; k < entry["keyframes"].size(); ++k) {
      const auto& frame = entry["keyframes"][k];
      const std::string frame_key = key + ".keyframes[" + std::to_string(k) + "]";
      MotionKeyframe keyframe;
      if (!frame.contains("phase") || !frame["phase"].is_number()) throw key_error(path, frame_key + ".phase", "expected a number");
      keyframe.phase = frame["phase"].get<double>();
      const double previous = motion.keyframes.empty() ? -1.0 : motion.keyframes.back().phase;
      if (!(keyframe.phase > previous) || keyframe.phase < 0 || keyframe.phase > 1) {
        throw key_error(path, frame_key + ".phase", "phases must increase within [0, 1]");
      }
      if (frame.contains("pose")) {
        if (!frame["pose"].is_object()) throw key_error(path, frame_key + ".pose", "expected joint name -> [x, y, z]");
        for (const auto& [joint, value] : frame["pose"].items()) {
          const std::string joint_key = frame_key + ".pose." + joint;
          if (!value.is_array() || value.size() != 3) throw key_error(path, joint_key, "expected [x, y, z] (radians)");
          Eigen::Vector3d rotation;
          for (int c = 0; c < 3; ++c) {
            if (!value[c].is_number() || !std::isfinite(value[c].get<double>())) {
              throw key_error(path, joint_key, "expected three finite numbers");
            }
            rotation[c] = value[c].get<double>();
          }
          keyframe.pose[joint] = rotation;
        }
      }
      motion.keyframes.push_back(keyframe);
    }
    if (motion.keyframes.front().phase != 0.0 || motion.keyframes.back().phase != 1.0) {
      throw key_error(path, key + ".keyframes", "the first keyframe must be at phase 0 and the last at phase 1");
    }
    library[name] = motion;
  }
  return library;
}

std::string default_motions_path() {
  if (const char* path = std::getenv("VAREN_MOTIONS")) return path;
  return (std::filesystem::path(VAREN_SOURCE_DIR) / "share" / "configs" / "motions.json").string();
}

Eigen::MatrixX3d motion_body_pose_at(const Motion& motion, const model::BodyModel& model, double phase) {
  std::set<std::string> joints;
  for (const MotionKeyframe& keyframe : motion.keyframes) {
    for (const auto& [joint, rotation] : keyframe.pose) joints.insert(joint);
  }
  Eigen::MatrixX3d body_pose = Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3);
  if (motion.keyframes.empty()) return body_pose;
  phase = std::clamp(phase, 0.0, 1.0);
  std::size_t next = 1;
  while (next < motion.keyframes.size() && motion.keyframes[next].phase < phase) ++next;
  const MotionKeyframe& a = motion.keyframes[next >= motion.keyframes.size() ? motion.keyframes.size() - 1 : next - 1];
  const MotionKeyframe& b = motion.keyframes[std::min(next, motion.keyframes.size() - 1)];
  const double span = b.phase - a.phase;
  const double s = span > 0 ? (phase - a.phase) / span : 0.0;
  const double eased = s * s * (3.0 - 2.0 * s);  // Smoothstep: zero velocity at every keyframe.
  for (const std::string& joint : joints) {
    const int j = model.joint_index(joint);
    if (j == 0) throw Error("motion '" + motion.name + "': joint '" + joint + "' is the root; motions pose body joints only");
    body_pose.row(j - 1) =
        model::axis_angle(quaternion(rotation_at(a, joint)).slerp(eased, quaternion(rotation_at(b, joint))).normalized())
            .transpose();
  }
  return body_pose;
}

Eigen::MatrixX3d motion_body_pose(const Motion& motion, const model::BodyModel& model, int frame, int frames) {
  // A whole number of cycles ends where it began, so the last frame is one step before phase 1.
  const double progress = frames > 1 ? static_cast<double>(frame) / frames : 0.0;
  double phase = progress * motion.cycles;
  phase -= std::floor(phase);
  return motion_body_pose_at(motion, model, phase);
}

}  // namespace varen::tools

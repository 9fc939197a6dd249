#include "varen/tools/simulator/motions.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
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
  const nlohmann::json document = model::read_json_file(path);
  const model::JsonField root(document, path);
  if (!document.is_object() || !document.contains("motions") || !document["motions"].is_object()) {
    throw key_error(path, "motions", "expected an object of motion name -> {cycles, keyframes}");
  }
  root.expect_keys({"description", "units", "motions"});
  if (root.has("units")) root["units"].name_of<int>({{"radians", 0}}, "units");
  MotionLibrary library;
  for (const auto& [name, entry] : root["motions"].members()) {
    entry.expect_keys({"description", "cycles", "keyframes"});
    Motion motion;
    motion.name = name;
    if (entry.has("cycles")) {
      const model::JsonField cycles = entry["cycles"];
      if (!cycles.value().is_number() || !(cycles.number() > 0)) throw cycles.error("expected a positive number");
      motion.cycles = cycles.number();
    }
    const model::JsonField keyframes = entry["keyframes"];
    if (!keyframes.value().is_array() || keyframes.value().empty()) {
      throw keyframes.error("expected a non-empty list of {phase, pose}");
    }
    for (const model::JsonField& frame : keyframes.elements()) {
      frame.expect_keys({"phase", "pose"});
      MotionKeyframe keyframe;
      keyframe.phase = frame["phase"].number();
      const double previous = motion.keyframes.empty() ? -1.0 : motion.keyframes.back().phase;
      if (!(keyframe.phase > previous) || keyframe.phase < 0 || keyframe.phase > 1) {
        throw frame["phase"].error("phases must increase within [0, 1]");
      }
      if (frame.has("pose")) {
        const model::JsonField pose = frame["pose"];
        if (!pose.value().is_object()) throw pose.error("expected joint name -> [x, y, z]");
        for (const auto& [joint, value] : pose.members()) {
          if (!value.value().is_array() || value.value().size() != 3) throw value.error("expected [x, y, z] (radians)");
          keyframe.pose[joint] = value.numbers(3);
        }
      }
      motion.keyframes.push_back(keyframe);
    }
    if (motion.keyframes.front().phase != 0.0 || motion.keyframes.back().phase != 1.0) {
      throw keyframes.error("the first keyframe must be at phase 0 and the last at phase 1");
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
    if (j == 0)
      throw Error("motion '" + motion.name + "': joint '" + joint + "' is the root; motions pose body joints only");
    body_pose.row(j - 1) =
        model::axis_angle(
            quaternion(rotation_at(a, joint)).slerp(eased, quaternion(rotation_at(b, joint))).normalized())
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

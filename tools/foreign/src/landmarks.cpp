#include "varen/tools/foreign/landmarks.h"

#include <limits>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

// The vertex of `bone`'s region that lies farthest along `direction`.
int extreme_vertex(const model::TriangleMesh& rest, const std::vector<int>& dominant_bone, int bone,
                   const Eigen::Vector3d& direction, const std::string& name) {
  int best = -1;
  double best_value = -std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < rest.vertices.rows(); ++v) {
    if (dominant_bone[static_cast<size_t>(v)] != bone) continue;
    const double value = rest.vertices.row(v).dot(direction);
    if (value > best_value) {
      best_value = value;
      best = static_cast<int>(v);
    }
  }
  if (best < 0) throw Error("foreign horse: landmark '" + name + "': its bone has no vertices");
  return best;
}

// The vertex nearest to `point`, among those of `bone` when it is not negative.
int nearest_vertex(const model::TriangleMesh& rest, const Eigen::Vector3d& point,
                   const std::vector<int>& dominant_bone = {}, int bone = -1) {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < rest.vertices.rows(); ++v) {
    if (bone >= 0 && dominant_bone[static_cast<size_t>(v)] != bone) continue;
    const double distance = (rest.vertices.row(v).transpose() - point).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      best = static_cast<int>(v);
    }
  }
  if (best < 0) throw Error("foreign horse: a landmark's bone has no vertices");
  return best;
}

}  // namespace

std::vector<std::string> foreign_landmark_names() {
  return {"lfront_foot_tip",
          "rfront_foot_tip",
          "lback_foot_tip",
          "rback_foot_tip",
          "lear_tip",
          "rear_tip",
          "tail_tip",
          "nose",
          "withers",
          "leye",
          "reye",
          "lshoulder_point",
          "lbuttock_point"};
}

std::map<std::string, int> foreign_landmark_vertices(const ForeignSkeleton& skeleton, const ForeignTrunk& trunk,
                                                     const model::TriangleMesh& rest,
                                                     const std::vector<int>& dominant_bone) {
  std::map<std::string, int> landmarks;
  auto extreme = [&](const std::string& name, const std::string& bone, const Eigen::Vector3d& direction) {
    landmarks[name] = extreme_vertex(rest, dominant_bone, skeleton.index(bone), direction.normalized(), name);
  };
  // Toe tips: the front edge of the sole (the flat sole makes a steeper direction ambiguous).
  const Eigen::Vector3d toe(0.15, -1.0, 0.0);
  extreme("lfront_foot_tip", "fore_left_hoof", toe);
  extreme("rfront_foot_tip", "fore_right_hoof", toe);
  extreme("lback_foot_tip", "hind_left_hoof", toe);
  extreme("rback_foot_tip", "hind_right_hoof", toe);
  for (const auto& [name, bone] :
       {std::pair<std::string, std::string>{"lear_tip", "ear_left"}, {"rear_tip", "ear_right"}}) {
    const ForeignBone& ear = skeleton.bones[static_cast<size_t>(skeleton.index(bone))];
    extreme(name, bone, ear.tail - ear.head);
  }
  const ForeignBone& tail_end = skeleton.bones[static_cast<size_t>(skeleton.index("tail_end"))];
  extreme("tail_tip", "tail_end", tail_end.tail - tail_end.head);
  const ForeignBone& head = skeleton.bones[static_cast<size_t>(skeleton.index("poll"))];
  extreme("nose", "poll", head.tail - head.head);
  // The crown of the withers ridge, on the midline.
  landmarks["withers"] = nearest_vertex(rest, Eigen::Vector3d(0.35 * trunk.half_length, trunk.withers + 0.05, 0.0));
  // The eyes sit on the sides of the head a third of the way from the poll to the muzzle.
  const Eigen::Vector3d axis = head.tail - head.head;
  const Eigen::Vector3d eye =
      head.head + 0.3 * axis + 0.1 * axis.norm() * Eigen::Vector3d(-axis.y(), axis.x(), 0.0).normalized();
  const int head_bone = skeleton.index("poll");
  landmarks["leye"] = nearest_vertex(rest, eye - Eigen::Vector3d(0.0, 0.0, 0.15), dominant_bone, head_bone);
  landmarks["reye"] = nearest_vertex(rest, eye + Eigen::Vector3d(0.0, 0.0, 0.15), dominant_bone, head_bone);
  // Point of the shoulder: the left side's surface in front of the shoulder joint.
  const ForeignBone& arm = skeleton.bones[static_cast<size_t>(skeleton.index("fore_left_arm"))];
  landmarks["lshoulder_point"] = nearest_vertex(rest, arm.head + Eigen::Vector3d(0.12, 0.0, -0.12));
  // Point of the buttock: the rear-most bulge of the left hindquarter.
  const ForeignBone& thigh = skeleton.bones[static_cast<size_t>(skeleton.index("hind_left_thigh"))];
  landmarks["lbuttock_point"] =
      nearest_vertex(rest, Eigen::Vector3d(-trunk.half_length - 0.15, thigh.head.y(), thigh.head.z() - 0.05));
  return landmarks;
}

}  // namespace varen::tools

#include "varen/tools/foreign/skeleton.h"

#include <cmath>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// The tail's four segment directions (x back is negative, y up) for each carriage; each segment
// is a quarter of the tail's length.
std::vector<Eigen::Vector2d> tail_directions(TailCarriage carriage) {
  switch (carriage) {
    case TailCarriage::kRaised:
      return {{-0.7, 0.7}, {-0.98, 0.2}, {-0.55, -0.83}, {-0.25, -0.97}};
    case TailCarriage::kStreaming:
      return {{-0.85, -0.2}, {-0.95, -0.3}, {-0.94, -0.34}, {-0.9, -0.44}};
    case TailCarriage::kHanging:
      break;
  }
  return {{-0.6, -0.8}, {-0.25, -0.97}, {-0.1, -0.99}, {-0.05, -1.0}};
}

Eigen::Vector3d at(double x, double y, double z) { return Eigen::Vector3d(x, y, z); }

}  // namespace

int ForeignSkeleton::index(const std::string& name) const {
  for (int b = 0; b < size(); ++b) {
    if (bones[static_cast<size_t>(b)].name == name) return b;
  }
  std::string known;
  for (const ForeignBone& bone : bones) known += (known.empty() ? "" : ", ") + bone.name;
  throw Error("foreign horse: no bone '" + name + "' (known: " + known + ")");
}

ForeignTrunk foreign_trunk(const ForeignAnatomy& a) {
  // Laid out in units of the anatomy's ratios (withers near 1), scaled to metres at the end.
  const double belly = a.leg_length - 0.03;
  const double back = belly + a.barrel_depth;
  const double withers = back + a.withers;
  const double s = a.withers_height / withers;
  const double half = 0.5 * a.body_length;
  ForeignTrunk t;
  t.scale = s;
  t.half_length = s * half;
  t.belly = s * belly;
  t.back = s * back;
  t.withers = a.withers_height;
  t.croup = s * (withers + a.croup);
  t.half_width = s * a.barrel_width * a.barrel_depth;
  t.elbow = s * a.leg_length;
  const double croup_x = -0.5 * half;
  const double tail_x = -half - 0.02;
  const double tail_y = withers + a.croup - 0.05 - std::tan(a.croup_slope_deg * kDegree) * (croup_x - tail_x);
  t.tail_root = s * at(tail_x, tail_y, 0.0);
  t.neck_base = s * at(0.72 * half, back - 0.13, 0.0);
  const double neck = a.neck_angle_deg * kDegree, head = a.head_angle_deg * kDegree;
  t.poll = t.neck_base + s * a.neck_length * at(std::cos(neck), std::sin(neck), 0.0);
  t.muzzle = t.poll + s * a.head_length * at(std::cos(head), -std::sin(head), 0.0);
  return t;
}

ForeignSkeleton build_foreign_skeleton(const ForeignAnatomy& a) {
  const ForeignTrunk t = foreign_trunk(a);
  const double s = t.scale, h = t.half_length, e = t.elbow;
  ForeignSkeleton skeleton;
  auto add = [&](const std::string& name, const std::string& parent, const Eigen::Vector3d& head,
                 const Eigen::Vector3d& tail) {
    skeleton.bones.push_back({name, parent.empty() ? -1 : skeleton.index(parent), head, tail});
  };
  const Eigen::Vector3d loin = at(-0.2 * h, t.back - 0.1 * s, 0.0);
  const Eigen::Vector3d chest = at(0.3 * h, t.back - 0.11 * s, 0.0);
  add("pelvis", "", at(-0.55 * h, t.back - 0.1 * s, 0.0), loin);
  add("loin", "pelvis", loin, chest);
  add("chest", "loin", chest, t.neck_base);
  const Eigen::Vector3d neck_mid = 0.5 * (t.neck_base + t.poll);
  add("neck_root", "chest", t.neck_base, neck_mid);
  add("neck_mid", "neck_root", neck_mid, t.poll);
  add("poll", "neck_mid", t.poll, t.muzzle);
  const Eigen::Vector3d forehead = t.poll + 0.1 * (t.muzzle - t.poll);
  for (int side : {-1, 1}) {
    const std::string name = side < 0 ? "ear_left" : "ear_right";
    const Eigen::Vector3d root = forehead + s * at(-0.03, 0.035, 0.045 * side);
    add(name, "poll", root, root + s * a.ear_length * at(-0.12, 0.96, 0.25 * side).normalized());
  }
  for (int side : {-1, 1}) {
    const std::string pre = side < 0 ? "fore_left_" : "fore_right_";
    const double z = side * 0.62 * t.half_width;
    const Eigen::Vector3d scapula = at(0.45 * h, t.back - 0.04 * s, side * 0.45 * t.half_width);
    const Eigen::Vector3d shoulder = at(0.92 * h, e + 0.2 * s, z);
    const Eigen::Vector3d elbow = at(0.68 * h, e, z);
    const Eigen::Vector3d knee = at(0.7 * h, 0.47 * e, z);
    const Eigen::Vector3d fetlock = at(0.7 * h, 0.19 * e, z);
    const Eigen::Vector3d coronet = fetlock + s * at(0.035, 0.065 - 0.19 * a.leg_length, 0.0);
    const Eigen::Vector3d toe = at(coronet.x() + 0.03 * s, 0.0, z);
    add(pre + "shoulder", "chest", scapula, shoulder);
    add(pre + "arm", pre + "shoulder", shoulder, elbow);
    add(pre + "forearm", pre + "arm", elbow, knee);
    add(pre + "cannon", pre + "forearm", knee, fetlock);
    add(pre + "pastern", pre + "cannon", fetlock, coronet);
    add(pre + "hoof", pre + "pastern", coronet, toe);
  }
  for (int side : {-1, 1}) {
    const std::string pre = side < 0 ? "hind_left_" : "hind_right_";
    const double z = side * 0.58 * t.half_width;
    const Eigen::Vector3d hip = at(-0.6 * h, t.back - 0.2 * s, side * 0.55 * t.half_width);
    const Eigen::Vector3d stifle = at(-0.5 * h, 0.92 * e, z);
    const Eigen::Vector3d hock = at(-0.88 * h, 0.6 * e, z);
    const Eigen::Vector3d fetlock = at(-0.84 * h, 0.19 * e, z);
    const Eigen::Vector3d coronet = fetlock + s * at(0.03, 0.065 - 0.19 * a.leg_length, 0.0);
    const Eigen::Vector3d toe = at(coronet.x() + 0.03 * s, 0.0, z);
    add(pre + "thigh", "pelvis", hip, stifle);
    add(pre + "gaskin", pre + "thigh", stifle, hock);
    add(pre + "cannon", pre + "gaskin", hock, fetlock);
    add(pre + "pastern", pre + "cannon", fetlock, coronet);
    add(pre + "hoof", pre + "pastern", coronet, toe);
  }
  const std::vector<Eigen::Vector2d> directions = tail_directions(a.tail);
  const char* names[] = {"tail_root", "tail_upper", "tail_lower", "tail_end"};
  Eigen::Vector3d point = t.tail_root;
  std::string parent = "pelvis";
  for (size_t i = 0; i < directions.size(); ++i) {
    const Eigen::Vector2d d = directions[i].normalized() * (0.25 * s * a.tail_length);
    const Eigen::Vector3d next = point + at(d.x(), d.y(), 0.0);
    add(names[i], parent, point, next);
    parent = names[i];
    point = next;
  }
  return skeleton;
}

std::vector<Eigen::Isometry3d> foreign_bone_transforms(const ForeignSkeleton& skeleton,
                                                       const Eigen::MatrixX3d& rotations) {
  if (rotations.rows() != skeleton.size()) {
    throw Error("foreign horse: a pose needs " + std::to_string(skeleton.size()) + " bone rotations, got " +
                std::to_string(rotations.rows()));
  }
  // G_b = G_parent * T(head_b - head_parent) * R_b, then the skinning transform G_b * T(-head_b).
  std::vector<Eigen::Isometry3d> global(static_cast<size_t>(skeleton.size()));
  std::vector<Eigen::Isometry3d> skinning(global.size());
  for (int b = 0; b < skeleton.size(); ++b) {
    const ForeignBone& bone = skeleton.bones[static_cast<size_t>(b)];
    const Eigen::Vector3d r = rotations.row(b).transpose();
    const double angle = r.norm();
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    if (angle > 0.0) local.linear() = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
    const Eigen::Vector3d offset =
        bone.parent < 0 ? bone.head
                        : Eigen::Vector3d(bone.head - skeleton.bones[static_cast<size_t>(bone.parent)].head);
    local.translation() = offset;
    global[static_cast<size_t>(b)] = bone.parent < 0 ? local : global[static_cast<size_t>(bone.parent)] * local;
    skinning[static_cast<size_t>(b)] = global[static_cast<size_t>(b)] * Eigen::Translation3d(-bone.head);
  }
  return skinning;
}

Eigen::MatrixX3d skin_vertices(const Eigen::MatrixX3d& rest, const model::SparseRowMatrix& weights,
                               const std::vector<Eigen::Isometry3d>& transforms) {
  if (weights.rows() != rest.rows() || weights.cols() != static_cast<Eigen::Index>(transforms.size())) {
    throw Error("foreign horse: skinning weights are " + std::to_string(weights.rows()) + " x " +
                std::to_string(weights.cols()) + ", expected " + std::to_string(rest.rows()) + " x " +
                std::to_string(transforms.size()));
  }
  Eigen::MatrixX3d posed(rest.rows(), 3);
  for (Eigen::Index v = 0; v < rest.rows(); ++v) {
    Eigen::Matrix<double, 3, 4> blended = Eigen::Matrix<double, 3, 4>::Zero();
    for (model::SparseRowMatrix::InnerIterator it(weights, v); it; ++it) {
      blended += it.value() * transforms[static_cast<size_t>(it.col())].matrix().topRows<3>();
    }
    posed.row(v) = (blended.leftCols<3>() * rest.row(v).transpose() + blended.col(3)).transpose();
  }
  return posed;
}

}  // namespace varen::tools

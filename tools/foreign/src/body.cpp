#include "varen/tools/foreign/body.h"

#include <cmath>

namespace varen::tools {
namespace {

struct Section {
  double t, sagittal, lateral;  // Position along the segment in [0, 1]; radii in metres.
};

SkinPrimitive segment(const std::string& name, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                      const std::vector<Section>& sections, double blend) {
  SkinPrimitive p;
  p.name = name;
  p.from = from;
  p.to = to;
  for (const Section& s : sections) p.sections.emplace_back(s.t, s.sagittal, s.lateral);
  p.blend = blend;
  return p;
}

SkinPrimitive ellipsoid(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& radii,
                        double blend) {
  SkinPrimitive p;
  p.name = name;
  p.is_ellipsoid = true;
  p.from = centre;
  p.radii = radii;
  p.blend = blend;
  return p;
}

class SkinBuilder {
 public:
  SkinBuilder(const ForeignAnatomy& anatomy, const ForeignSkeleton& skeleton)
      : a_(anatomy), k_(skeleton), t_(foreign_trunk(anatomy)), s_(t_.scale) {}

  std::vector<SkinPrimitive> build() {
    trunk();
    neck_and_head();
    for (const char* side : {"left", "right"}) foreleg(side);
    for (const char* side : {"left", "right"}) hind_leg(side);
    tail();
    return std::move(primitives_);
  }

 private:
  const ForeignBone& bone(const std::string& name) const { return k_.bones[static_cast<size_t>(k_.index(name))]; }
  Eigen::Vector3d v(double x, double y, double z) const { return Eigen::Vector3d(x, y, z); }

  void trunk() {
    const double h = t_.half_length, w = t_.half_width, depth = t_.back - t_.belly;
    const double centre = 0.5 * (t_.back + t_.belly);
    primitives_.push_back(segment("barrel", v(-0.72 * h, centre, 0.0), v(0.66 * h, centre, 0.0),
                                  {{0.0, 0.42 * depth, 0.85 * w},
                                   {0.35, 0.5 * depth, w},
                                   {0.7, 0.5 * depth, 0.93 * w},
                                   {1.0, 0.43 * depth, 0.72 * w}},
                                  0.0));
    // The chest and the shoulders in front of the barrel.
    primitives_.push_back(
        ellipsoid("chest", v(0.72 * h, centre + 0.03 * s_, 0.0), v(0.28 * h, 0.47 * depth, 0.74 * w), 0.06 * s_));
    // The rump rises from the barrel to the croup's height, the buttocks round it off behind.
    const double rump_centre = centre + 0.04 * s_;
    primitives_.push_back(
        ellipsoid("rump", v(-0.62 * h, rump_centre, 0.0), v(0.42 * h, t_.croup - rump_centre, 0.93 * w), 0.07 * s_));
    for (int side : {-1, 1}) {
      primitives_.push_back(ellipsoid(side < 0 ? "buttock_left" : "buttock_right",
                                      v(-0.84 * h, centre - 0.02 * s_, side * 0.48 * w),
                                      v(0.18 * h, 0.44 * depth, 0.5 * w), 0.05 * s_));
    }
    primitives_.push_back(segment("croup", v(-0.5 * h, t_.croup - 0.07 * s_, 0.0), t_.tail_root,
                                  {{0.0, 0.07 * s_, 0.62 * w}, {1.0, 0.045 * s_, 0.2 * w}}, 0.06 * s_));
    // A ridge along the back whose crown is the top of the withers.
    const double ridge = 0.05 * s_;
    const double crown = t_.withers - t_.back + ridge;
    primitives_.push_back(segment("withers", v(0.05 * h, t_.back - ridge, 0.0), v(0.62 * h, t_.back - 1.2 * ridge, 0.0),
                                  {{0.0, ridge, 0.1 * s_}, {0.55, crown, 0.075 * s_}, {1.0, ridge, 0.06 * s_}},
                                  0.05 * s_));
  }

  void neck_and_head() {
    const Eigen::Vector3d n = (t_.poll - t_.neck_base).normalized();
    const Eigen::Vector3d up(-n.y(), n.x(), 0.0);  // Towards the crest, perpendicular to the neck.
    primitives_.push_back(
        segment("neck", t_.neck_base, t_.poll,
                {{0.0, 0.18 * s_, 0.12 * s_}, {0.5, 0.12 * s_, 0.08 * s_}, {1.0, 0.085 * s_, 0.06 * s_}}, 0.06 * s_));
    const double length = (t_.poll - t_.neck_base).norm();
    const double crest = (0.025 + 0.05 * a_.crest) * s_;
    primitives_.push_back(
        segment("crest", t_.neck_base + 0.12 * s_ * up + 0.15 * length * n, t_.poll + 0.05 * s_ * up - 0.1 * length * n,
                {{0.0, 0.03 * s_, 0.05 * s_}, {0.45, crest, 0.05 * s_}, {1.0, 0.025 * s_, 0.035 * s_}}, 0.05 * s_));
    if (a_.mane > 0.008) {
      // The mane falls to the horse's right.
      const Eigen::Vector3d right(0.0, 0.0, 0.02 * s_);
      primitives_.push_back(segment("mane", t_.neck_base + (0.14 * s_ + crest) * up + 0.1 * length * n + right,
                                    t_.poll + 0.08 * s_ * up + right,
                                    {{0.0, 0.4 * a_.mane * s_, 0.02 * s_},
                                     {0.4, a_.mane * s_, 0.025 * s_},
                                     {1.0, 0.5 * a_.mane * s_, 0.018 * s_}},
                                    0.03 * s_));
    }
    const double head_length = (t_.muzzle - t_.poll).norm();
    const double jowl = 0.5 * a_.head_depth * head_length;
    const Eigen::Vector3d axis = (t_.muzzle - t_.poll).normalized();
    const Eigen::Vector3d below(axis.y(), -axis.x(), 0.0);  // Towards the jaw.
    primitives_.push_back(segment("head", t_.poll, t_.muzzle,
                                  {{0.0, 0.75 * jowl, 0.68 * jowl},
                                   {0.3, 0.8 * jowl, 0.62 * jowl},
                                   {0.7, 0.62 * jowl, 0.5 * jowl},
                                   {1.0, a_.muzzle * jowl, 0.7 * a_.muzzle * jowl}},
                                  0.04 * s_));
    const double cheek = a_.jaw * jowl;
    primitives_.push_back(ellipsoid("jowl", t_.poll + 0.22 * head_length * axis + 0.35 * jowl * below,
                                    v(0.7 * cheek, 0.75 * cheek, 0.66 * cheek), 0.04 * s_));
    primitives_.push_back(ellipsoid("muzzle", t_.muzzle - 0.5 * a_.muzzle * jowl * axis + 0.1 * jowl * below,
                                    a_.muzzle * jowl * v(0.8, 0.85, 0.72), 0.03 * s_));
    for (const char* name : {"ear_left", "ear_right"}) {
      const ForeignBone& ear = bone(name);
      primitives_.push_back(segment(
          name, ear.head, ear.tail,
          {{0.0, 0.034 * s_, 0.018 * s_}, {0.45, 0.036 * s_, 0.016 * s_}, {1.0, 0.008 * s_, 0.007 * s_}}, 0.015 * s_));
    }
  }

  void limb(const std::string& pre, const std::vector<std::pair<std::string, std::vector<Section>>>& parts,
            double first_blend) {
    for (size_t i = 0; i < parts.size(); ++i) {
      const ForeignBone& b = bone(pre + parts[i].first);
      primitives_.push_back(segment(b.name, b.head, b.tail, parts[i].second, i == 0 ? first_blend : 0.03 * s_));
    }
  }

  void hoof_and_joints(const std::string& pre, double joint_scale) {
    const double c = a_.leg_thickness * s_, f = a_.hoof_size * s_;
    const ForeignBone& cannon = bone(pre + "cannon");
    const ForeignBone& hoof = bone(pre + "hoof");
    primitives_.push_back(ellipsoid(pre + "knee", cannon.head, joint_scale * c * v(1.45, 1.6, 1.25), 0.02 * s_));
    primitives_.push_back(ellipsoid(pre + "fetlock", cannon.tail, c * v(1.45, 1.3, 1.2), 0.02 * s_));
    // The hoof wall reaches below the ground; the ground clip cuts the sole flat.
    const Eigen::Vector3d sole = Eigen::Vector3d(0.5 * (hoof.head.x() + hoof.tail.x()), -0.01 * s_, hoof.head.z());
    primitives_.push_back(
        segment(pre + "hoof", hoof.head, sole, {{0.0, 0.75 * f, 0.7 * f}, {1.0, f, 0.92 * f}}, 0.015 * s_));
  }

  void foreleg(const std::string& side) {
    const std::string pre = "fore_" + side + "_";
    const double c = a_.leg_thickness * s_;
    limb(pre,
         {{"arm", {{0.0, 0.11 * s_, 0.08 * s_}, {1.0, 0.08 * s_, 0.065 * s_}}},
          {"forearm", {{0.0, 0.075 * s_, 0.06 * s_}, {0.5, 0.06 * s_, 0.05 * s_}, {1.0, 1.25 * c, 1.15 * c}}},
          {"cannon", {{0.0, 1.15 * c, c}, {1.0, 1.05 * c, 0.92 * c}}},
          {"pastern", {{0.0, c, 0.95 * c}, {1.0, 0.95 * c, 0.9 * c}}}},
         0.07 * s_);
    hoof_and_joints(pre, 1.0);
  }

  void hind_leg(const std::string& side) {
    const std::string pre = "hind_" + side + "_";
    const double c = a_.leg_thickness * s_;
    limb(pre,
         {{"thigh", {{0.0, 0.2 * s_, 0.12 * s_}, {1.0, 0.14 * s_, 0.095 * s_}}},
          {"gaskin", {{0.0, 0.11 * s_, 0.075 * s_}, {0.6, 0.065 * s_, 0.05 * s_}, {1.0, 1.5 * c, 1.2 * c}}},
          {"cannon", {{0.0, 1.25 * c, c}, {1.0, 1.05 * c, 0.92 * c}}},
          {"pastern", {{0.0, c, 0.95 * c}, {1.0, 0.95 * c, 0.9 * c}}}},
         0.07 * s_);
    hoof_and_joints(pre, 1.2);
    // The point of the hock sticks out behind the joint.
    const ForeignBone& cannon = bone(pre + "cannon");
    primitives_.push_back(
        ellipsoid(pre + "hock_point", cannon.head + v(-1.3 * c, 0.5 * c, 0.0), c * v(0.9, 1.3, 0.8), 0.025 * s_));
  }

  void tail() {
    // The dock is narrow; the hair fans out fore and aft and is flat from side to side.
    limb("",
         {{"tail_root", {{0.0, 0.05 * s_, 0.045 * s_}, {1.0, 0.055 * s_, 0.04 * s_}}},
          {"tail_upper", {{0.0, 0.055 * s_, 0.04 * s_}, {1.0, 0.075 * s_, 0.035 * s_}}},
          {"tail_lower", {{0.0, 0.075 * s_, 0.035 * s_}, {1.0, 0.07 * s_, 0.03 * s_}}},
          {"tail_end", {{0.0, 0.07 * s_, 0.03 * s_}, {1.0, 0.03 * s_, 0.018 * s_}}}},
         0.04 * s_);
  }

  const ForeignAnatomy& a_;
  const ForeignSkeleton& k_;
  ForeignTrunk t_;
  double s_;
  std::vector<SkinPrimitive> primitives_;
};

}  // namespace

std::vector<SkinPrimitive> foreign_skin_primitives(const ForeignAnatomy& anatomy, const ForeignSkeleton& skeleton) {
  return SkinBuilder(anatomy, skeleton).build();
}

ImplicitBody foreign_implicit_body(const ForeignAnatomy& anatomy, const ForeignSkeleton& skeleton,
                                   double ground_blend) {
  return ImplicitBody(foreign_skin_primitives(anatomy, skeleton), ground_blend);
}

}  // namespace varen::tools

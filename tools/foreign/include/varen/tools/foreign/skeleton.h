#pragma once
// The skeleton of a foreign horse: 34 bones with names of its own (pelvis-to-poll spine, six bones
// per foreleg, five per hind leg, four in the tail, two ears), laid out from a ForeignAnatomy, and
// linear-blend skinning to pose a mesh bound to it.
//
// Frame: x forward, y up, the horse's left at -z, hooves on y = 0; all positions in metres.
// A pose is one local rotation per bone (axis-angle, radians, about the bone's head, expressed in
// the rest frame's axes, as smplx's body_pose): rotation about +z swings a hanging limb forward.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/tools/foreign/anatomy.h"

namespace varen::tools {

struct ForeignBone {
  std::string name;
  int parent = -1;       // Index of the parent bone, -1 for the root; parents come first.
  Eigen::Vector3d head;  // The joint the bone turns about (metres).
  Eigen::Vector3d tail;  // Its distal end (metres).
};

// Levels of the trunk in metres, shared by the skeleton and the skin so that both read one layout.
struct ForeignTrunk {
  double scale = 1.0;         // Metres per unit of the anatomy's ratios.
  double half_length = 0.0;   // Half the body length (shoulder point at +x, buttock at -x).
  double belly = 0.0;         // Height of the chest's underline.
  double back = 0.0;          // Height of the back line.
  double withers = 0.0;       // Height of the top of the withers (the anatomy's withers height).
  double croup = 0.0;         // Height of the top of the croup.
  double half_width = 0.0;    // Half-width of the barrel.
  double elbow = 0.0;         // Height of the elbow (the anatomy's leg length).
  Eigen::Vector3d tail_root;  // Where the dock leaves the croup.
  Eigen::Vector3d neck_base;  // Neck axis at the withers' front.
  Eigen::Vector3d poll;       // Neck axis at the head.
  Eigen::Vector3d muzzle;     // Front of the muzzle, on the head axis.
};

struct ForeignSkeleton {
  std::vector<ForeignBone> bones;
  // Index of the bone called `name`; throws varen::Error naming the bone when there is none.
  int index(const std::string& name) const;
  int size() const { return static_cast<int>(bones.size()); }
};

ForeignTrunk foreign_trunk(const ForeignAnatomy& anatomy);
ForeignSkeleton build_foreign_skeleton(const ForeignAnatomy& anatomy);

// World transforms of every bone for local rotations `rotations` (B x 3 axis-angles, radians);
// the rest pose (all zero) gives identities. Throws varen::Error when the row count is not B.
std::vector<Eigen::Isometry3d> foreign_bone_transforms(const ForeignSkeleton& skeleton,
                                                       const Eigen::MatrixX3d& rotations);

// Linear-blend skinning: rest V x 3, weights V x B (rows summing to one), one transform per bone.
Eigen::MatrixX3d skin_vertices(const Eigen::MatrixX3d& rest, const model::SparseRowMatrix& weights,
                               const std::vector<Eigen::Isometry3d>& transforms);

}  // namespace varen::tools

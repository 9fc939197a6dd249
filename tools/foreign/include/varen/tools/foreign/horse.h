#pragma once
// A foreign horse ready to pose: its skin meshed with a topology of its own (about 8k vertices by
// default, never the default model's count), its skeleton, bone-heat skinning weights, and the
// vertices of its anatomical landmarks under the default model's landmark names.
//
//   ForeignHorse horse = build_foreign_horse(random_foreign_anatomy(random));
//   TriangleMesh frame = pose_foreign_horse(horse, rotations);   // rotations: B x 3 axis-angles
//
// Frame: x forward, y up, the horse's left at -z, hooves on y = 0 in the rest pose (metres).

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/mesh.h"
#include "varen/tools/builder/bone_heat_weights.h"
#include "varen/tools/foreign/anatomy.h"
#include "varen/tools/foreign/skeleton.h"

namespace varen::tools {

struct ForeignHorseOptions {
  // Wanted vertex count of the skin (the mesher lands within a few percent).
  int target_vertices = 8000;
  // CGAL surface mesher criteria (metres): Delaunay ball radius, and the centre-to-surface
  // distance that keeps the ears and the tail's end.
  double mesher_radius = 0.02;
  double mesher_distance = 0.002;
  int remesh_iterations = 5;
  BoneHeatOptions skinning;
};

struct ForeignHorse {
  ForeignAnatomy anatomy;
  ForeignSkeleton skeleton;
  model::TriangleMesh rest;              // V x 3 vertices (metres), F x 3 faces, closed manifold.
  model::SparseRowMatrix weights;        // V x B skinning weights, rows summing to one.
  std::vector<int> dominant_bone;        // V: the bone with the largest weight.
  std::map<std::string, int> landmarks;  // Default-model landmark name -> vertex.
};

// Throws varen::Error when the skin does not mesh to one closed surface.
ForeignHorse build_foreign_horse(const ForeignAnatomy& anatomy, const ForeignHorseOptions& options = {});

// The skin posed by `rotations` (B x 3 local axis-angles, radians; foreign_skeleton.h), same faces.
model::TriangleMesh pose_foreign_horse(const ForeignHorse& horse, const Eigen::MatrixX3d& rotations);

// Bone name -> the vertices it dominates (for the capture's handler anchors).
std::map<std::string, std::vector<int>> foreign_bone_parts(const ForeignHorse& horse);

}  // namespace varen::tools

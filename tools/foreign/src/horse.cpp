#include "varen/tools/foreign/horse.h"

#include "varen/tools/builder/implicit_surface_mesher.h"
#include "varen/tools/foreign/body.h"
#include "varen/tools/foreign/landmarks.h"

namespace varen::tools {

ForeignHorse build_foreign_horse(const ForeignAnatomy& anatomy, const ForeignHorseOptions& options) {
  ForeignHorse horse;
  horse.anatomy = anatomy;
  horse.skeleton = build_foreign_skeleton(anatomy);
  const ForeignTrunk trunk = foreign_trunk(anatomy);
  const ImplicitBody body = foreign_implicit_body(anatomy, horse.skeleton);

  SurfaceMeshingOptions meshing;
  meshing.bounding_center = Eigen::Vector3d(0.0, 0.5 * (trunk.back + trunk.belly), 0.0);
  double reach = 0.0;
  for (const ForeignBone& bone : horse.skeleton.bones) {
    reach =
        std::max({reach, (bone.head - meshing.bounding_center).norm(), (bone.tail - meshing.bounding_center).norm()});
  }
  meshing.bounding_radius = reach + 0.3;
  meshing.radius = options.mesher_radius;
  meshing.distance = options.mesher_distance;
  meshing.target_vertices = options.target_vertices;
  meshing.remesh_iterations = options.remesh_iterations;
  const MeshedSurface surface = mesh_implicit_surface(body, meshing);
  horse.rest.vertices = surface.vertices;
  horse.rest.faces = surface.faces;

  std::vector<BoneSegment> bones;
  for (const ForeignBone& bone : horse.skeleton.bones) bones.push_back({bone.head, bone.tail});
  horse.weights = bone_heat_weights(horse.rest.vertices, horse.rest.faces, bones, options.skinning);
  horse.dominant_bone.assign(static_cast<size_t>(horse.rest.vertices.rows()), 0);
  for (Eigen::Index v = 0; v < horse.weights.outerSize(); ++v) {
    double largest = -1.0;
    for (model::SparseRowMatrix::InnerIterator it(horse.weights, v); it; ++it) {
      if (it.value() > largest) {
        largest = it.value();
        horse.dominant_bone[static_cast<size_t>(v)] = static_cast<int>(it.col());
      }
    }
  }
  horse.landmarks = foreign_landmark_vertices(horse.skeleton, trunk, horse.rest, horse.dominant_bone);
  return horse;
}

model::TriangleMesh pose_foreign_horse(const ForeignHorse& horse, const Eigen::MatrixX3d& rotations) {
  model::TriangleMesh posed;
  posed.vertices =
      skin_vertices(horse.rest.vertices, horse.weights, foreign_bone_transforms(horse.skeleton, rotations));
  posed.faces = horse.rest.faces;
  return posed;
}

std::map<std::string, std::vector<int>> foreign_bone_parts(const ForeignHorse& horse) {
  std::map<std::string, std::vector<int>> parts;
  for (size_t v = 0; v < horse.dominant_bone.size(); ++v) {
    parts[horse.skeleton.bones[static_cast<size_t>(horse.dominant_bone[v])].name].push_back(static_cast<int>(v));
  }
  return parts;
}

}  // namespace varen::tools

#pragma once
// First-hit ray shooting against a SceneMesh: the floor patch analytically, the faces with a
// model::TriangleTree.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "varen/tools/geometry/scene_mesh.h"

namespace varen::model {
class TriangleTree;
}  // namespace varen::model

namespace varen::tools {

struct RayHit {
  double distance = 0.0;   // Along the (unit) ray direction, metres.
  Eigen::Vector3d normal;  // Unit geometric normal of the surface, oriented towards the ray origin.
  PointLabel label = PointLabel::Horse;
  int horse_face = -1;  // SceneMesh::source_faces of the face hit (-1: not the horse).
};

// Builds the tree once per frame; `first_hit` is then safe to call from many threads at once.
// The scene must outlive the caster.
class RayCaster {
 public:
  // Throws varen::Error when the scene has neither a face nor a floor.
  explicit RayCaster(const SceneMesh& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // The nearest surface (face or floor patch) the ray origin + t * direction meets (t > 0,
  // `direction` of unit length), or nothing. Degenerate (zero-area) faces are never hit.
  std::optional<RayHit> first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

 private:
  const SceneMesh& scene_;
  std::vector<int> tree_faces_;                // Scene face of each tree face: the non-degenerate ones.
  std::unique_ptr<model::TriangleTree> tree_;  // Null when the scene has no non-degenerate face.
  Eigen::MatrixX3d face_normals_;
};

}  // namespace varen::tools

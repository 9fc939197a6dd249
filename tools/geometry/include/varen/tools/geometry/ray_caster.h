#pragma once
// First-hit ray shooting against a SceneMesh, with CGAL's AABB tree.

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "varen/tools/geometry/scene_mesh.h"

namespace varen::tools {

struct RayHit {
  double distance = 0.0;     // Along the (unit) ray direction, metres.
  Eigen::Vector3d normal;    // Unit geometric normal of the surface, oriented towards the ray origin.
  PointLabel label = PointLabel::Horse;
  int horse_face = -1;       // SceneMesh::source_faces of the face hit (-1: not the horse).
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
  struct Tree;
  const SceneMesh& scene_;
  std::unique_ptr<Tree> tree_;  // Null when the scene has no faces.
  Eigen::MatrixX3d face_normals_;
};

}  // namespace varen::tools

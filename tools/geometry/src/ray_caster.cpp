#include "varen/tools/geometry/ray_caster.h"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "varen/model/error.h"
#include "varen/model/spatial/triangle_tree.h"

namespace varen::tools {

RayCaster::RayCaster(const SceneMesh& scene) : scene_(scene) {
  if (scene.num_faces() == 0 && !scene.floor) throw Error("ray caster: the scene has neither faces nor a floor");
  if (scene.num_faces() == 0) return;
  face_normals_.resize(scene.num_faces(), 3);
  for (Eigen::Index f = 0; f < scene.num_faces(); ++f) {
    const Eigen::Vector3d a = scene.vertices.row(scene.faces(f, 0));
    const Eigen::Vector3d b = scene.vertices.row(scene.faces(f, 1));
    const Eigen::Vector3d c = scene.vertices.row(scene.faces(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double norm = n.norm();
    face_normals_.row(f) = norm > 0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
    if (norm > 0) tree_faces_.push_back(static_cast<int>(f));
  }
  if (tree_faces_.empty()) {
    if (!scene.floor) throw Error("ray caster: every face of the scene is degenerate");
    return;
  }
  Eigen::MatrixX3i faces(static_cast<Eigen::Index>(tree_faces_.size()), 3);
  for (std::size_t k = 0; k < tree_faces_.size(); ++k)
    faces.row(static_cast<Eigen::Index>(k)) = scene.faces.row(tree_faces_[k]);
  tree_ = std::make_unique<model::TriangleTree>(scene.vertices, faces);
}

RayCaster::~RayCaster() = default;

std::optional<RayHit> RayCaster::first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  std::optional<RayHit> result;
  if (scene_.floor) {
    const FloorPatch& floor = *scene_.floor;
    const double denominator = floor.normal.dot(direction);
    if (denominator != 0.0) {
      const double t = floor.normal.dot(floor.center - origin) / denominator;
      const Eigen::Vector3d offset = origin + t * direction - floor.center;
      if (t > 0 && std::abs(offset.dot(floor.u_axis)) <= floor.half_u &&
          std::abs(offset.dot(floor.v_axis())) <= floor.half_v) {
        result = RayHit{t, denominator < 0 ? floor.normal : Eigen::Vector3d(-floor.normal), PointLabel::Floor, -1};
      }
    }
  }
  if (!tree_) return result;
  // No hit where the ray runs inside a triangle's plane: a grazing hit no scanner returns.
  const auto hit = tree_->first_ray_hit(origin, direction);
  if (!hit) return result;
  const double distance = (hit->point - origin).dot(direction);
  if (result && result->distance <= distance) return result;
  const int face = tree_faces_[static_cast<std::size_t>(hit->face)];
  Eigen::Vector3d normal = face_normals_.row(face);
  if (normal.dot(direction) > 0) normal = -normal;
  return RayHit{distance, normal, static_cast<PointLabel>(scene_.labels[face]), scene_.source_faces[face]};
}

}  // namespace varen::tools

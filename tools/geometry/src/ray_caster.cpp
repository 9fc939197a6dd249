#include "varen/tools/geometry/ray_caster.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

// Inexact constructions are fine here: hit points are noised by millimetres afterwards, and the
// plain kernel shoots about twice as fast as the filtered one.
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Traits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Point to_point(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }

}  // namespace

struct RayCaster::Tree {
  std::vector<Triangle> triangles;
  std::vector<int> face_ids;  // Scene face of triangles[i] (degenerate faces are left out).
  varen::tools::Tree tree;
};

RayCaster::RayCaster(const SceneMesh& scene) : scene_(scene) {
  if (scene.num_faces() == 0 && !scene.floor) throw Error("ray caster: the scene has neither faces nor a floor");
  if (scene.num_faces() == 0) return;
  tree_ = std::make_unique<Tree>();
  face_normals_.resize(scene.num_faces(), 3);
  tree_->triangles.reserve(scene.num_faces());
  for (Eigen::Index f = 0; f < scene.num_faces(); ++f) {
    const Eigen::Vector3d a = scene.vertices.row(scene.faces(f, 0));
    const Eigen::Vector3d b = scene.vertices.row(scene.faces(f, 1));
    const Eigen::Vector3d c = scene.vertices.row(scene.faces(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double norm = n.norm();
    face_normals_.row(f) = norm > 0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
    if (!(norm > 0)) continue;
    tree_->triangles.emplace_back(to_point(a), to_point(b), to_point(c));
    tree_->face_ids.push_back(static_cast<int>(f));
  }
  if (tree_->triangles.empty()) {
    tree_.reset();
    if (!scene.floor) throw Error("ray caster: every face of the scene is degenerate");
    return;
  }
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.build();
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
  const Kernel::Ray_3 ray(to_point(origin), Kernel::Vector_3(direction.x(), direction.y(), direction.z()));
  const auto hit = tree_->tree.first_intersection(ray);
  if (!hit) return result;
  // A segment means the ray runs inside the triangle's plane: a grazing hit no scanner returns.
  const Point* point = boost::get<Point>(&hit->first);
  if (point == nullptr) return result;
  const double distance = (Eigen::Vector3d(point->x(), point->y(), point->z()) - origin).dot(direction);
  if (result && result->distance <= distance) return result;
  const int face = tree_->face_ids[static_cast<std::size_t>(hit->second - tree_->triangles.cbegin())];
  Eigen::Vector3d normal = face_normals_.row(face);
  if (normal.dot(direction) > 0) normal = -normal;
  return RayHit{distance, normal, static_cast<PointLabel>(scene_.labels[face]), scene_.source_faces[face]};
}

}  // namespace varen::tools

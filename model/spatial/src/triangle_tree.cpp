#include "varen/model/spatial/triangle_tree.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <string>
#include <vector>

#include "varen/model/error.h"

namespace varen::model {
namespace {

// Inexact constructions are enough: callers need points to double round-off, not exact
// predicates, and the plain kernel queries about twice as fast as the filtered one.
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Point to_point(const Eigen::Vector3d& p) { return Point(p.x(), p.y(), p.z()); }

Eigen::Vector3d to_vector(const Point& p) { return Eigen::Vector3d(p.x(), p.y(), p.z()); }

}  // namespace

struct TriangleTree::Tree {
  std::vector<Triangle> triangles;  // The primitives refer to these by iterator: never resized after the build.
  AabbTree tree;

  int face_of(TriangleIterator primitive) const { return static_cast<int>(primitive - triangles.cbegin()); }
};

TriangleTree::TriangleTree(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces)
    : tree_(std::make_unique<Tree>()) {
  if (faces.rows() == 0) throw Error("triangle tree: the mesh has no faces");
  const Eigen::Index v = vertices.rows();
  if (faces.minCoeff() < 0 || faces.maxCoeff() >= v)
    throw Error("triangle tree: a face has a vertex index outside [0, " + std::to_string(v) + ")");
  tree_->triangles.reserve(static_cast<std::size_t>(faces.rows()));
  auto corner = [&](Eigen::Index f, int k) { return to_point(vertices.row(faces(f, k)).transpose()); };
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    tree_->triangles.emplace_back(corner(f, 0), corner(f, 1), corner(f, 2));
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  // Both indices are built here, not lazily by the first query, so that concurrent queries only
  // read. The k-d tree that starts every distance query goes first: building the hierarchy
  // reorders the primitives, and the k-d tree's order decides which of two equally near faces
  // (a shared edge or corner) a query returns.
  tree_->tree.accelerate_distance_queries();
  tree_->tree.build();
}

TriangleTree::~TriangleTree() = default;

int TriangleTree::num_faces() const { return static_cast<int>(tree_->triangles.size()); }

TriangleTree::SurfacePoint TriangleTree::closest_point(const Eigen::Vector3d& query) const {
  const auto [closest, primitive] = tree_->tree.closest_point_and_primitive(to_point(query));
  return {to_vector(closest), tree_->face_of(primitive)};
}

double TriangleTree::squared_distance(const Eigen::Vector3d& query) const {
  return tree_->tree.squared_distance(to_point(query));
}

std::optional<TriangleTree::SurfacePoint> TriangleTree::first_ray_hit(const Eigen::Vector3d& origin,
                                                                      const Eigen::Vector3d& direction) const {
  const Kernel::Ray_3 ray(to_point(origin), Kernel::Vector_3(direction.x(), direction.y(), direction.z()));
  const auto hit = tree_->tree.first_intersection(ray);
  if (!hit) return std::nullopt;
  const Point* point = boost::get<Point>(&hit->first);
  if (point == nullptr) return std::nullopt;
  return SurfacePoint{to_vector(*point), tree_->face_of(hit->second)};
}

bool TriangleTree::segment_hits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return tree_->tree.do_intersect(Kernel::Segment_3(to_point(a), to_point(b)));
}

}  // namespace varen::model

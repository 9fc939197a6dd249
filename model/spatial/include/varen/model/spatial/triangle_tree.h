#pragma once
// A bounding-box hierarchy over a fixed set of triangles (CGAL's AABB tree, behind a private
// implementation so that users neither include nor link CGAL): the closest point of the surface,
// the squared distance to it, the first hit of a ray and whether a segment crosses the surface.
//
// Coordinates are those of `vertices` (metres throughout the toolkit). Every query is exact up to
// double round-off and deterministic: the same triangles in the same order give the same answers,
// ties included. Queries are const and safe to run from many threads at once.

#include <Eigen/Core>
#include <memory>
#include <optional>

namespace varen::model {

class TriangleTree {
 public:
  // Copies the triangles `faces` (F x 3 rows of `vertices`, V x 3) and builds the tree, so the
  // matrices need not outlive it. Degenerate triangles take part like any other. Throws
  // varen::Error when `faces` has no rows or an index outside [0, V).
  TriangleTree(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);
  ~TriangleTree();
  TriangleTree(const TriangleTree&) = delete;
  TriangleTree& operator=(const TriangleTree&) = delete;

  int num_faces() const;

  // A point of the surface and the face it lies on (a row of `faces`).
  struct SurfacePoint {
    Eigen::Vector3d point;
    int face = -1;
  };

  // The point of the triangles nearest to `query`.
  SurfacePoint closest_point(const Eigen::Vector3d& query) const;

  // The squared distance from `query` to the triangles.
  double squared_distance(const Eigen::Vector3d& query) const;

  // The first point where the ray origin + t * direction (t >= 0) meets a triangle, or nothing
  // when it meets none or when its first meeting is a segment (the ray runs in a triangle's
  // plane). `direction` need not be of unit length.
  std::optional<SurfacePoint> first_ray_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

  // True when the closed segment from `a` to `b` meets a triangle.
  bool segment_hits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace varen::model

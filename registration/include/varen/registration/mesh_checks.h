#pragma once
// Sanity checks of a deformed mesh against the mesh it was deformed from (same faces): flipped
// triangles and self-intersections (CGAL Polygon_mesh_processing::self_intersections).
// Vertices are V x 3 (metres), faces F x 3 indices into them.

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace varen::registration {

// Faces whose normal turned by more than 90 degrees between `reference` and `deformed` (the dot
// product of the two face normals is negative), and faces that collapsed to zero area.
int count_flipped_faces(const Eigen::MatrixX3d& reference, const Eigen::MatrixX3d& deformed,
                        const Eigen::MatrixX3i& faces);

// Pairs (f, g), f < g, of faces that intersect other than along a shared edge or vertex. Throws
// varen::Error when the faces do not form a polygon mesh CGAL can build (non-manifold input).
std::vector<std::pair<int, int>> self_intersecting_face_pairs(const Eigen::MatrixX3d& vertices,
                                                              const Eigen::MatrixX3i& faces);

struct DeformationCheck {
  int flipped_faces = 0;  // count_flipped_faces(reference, deformed).
  // Intersecting face pairs of the reference, and pairs intersecting in the deformed mesh but not
  // in the reference; both -1 when the faces are not a polygon mesh CGAL can check (non-manifold).
  int reference_self_intersections = 0;
  int new_self_intersections = 0;
};

// Never throws for non-manifold faces: the self-intersection counts are -1 then.
DeformationCheck check_deformation(const Eigen::MatrixX3d& reference, const Eigen::MatrixX3d& deformed,
                                   const Eigen::MatrixX3i& faces);

}  // namespace varen::registration

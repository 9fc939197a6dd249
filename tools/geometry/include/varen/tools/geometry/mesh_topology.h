#pragma once
// Topology and geometry checks of a triangle mesh (CGAL Surface_mesh and Polygon_mesh_processing):
// what "watertight, manifold, genus 0, free of self-intersections" means for the model tests and
// the model builder.

#include <Eigen/Core>

namespace varen::tools {

struct MeshTopology {
  bool manifold = false;          // Every face could be added to a half-edge mesh and no vertex is pinched.
  bool closed = false;            // No border edges (watertight).
  int components = 0;             // Connected components.
  int euler_characteristic = 0;   // V - E + F over the vertices used by faces.
  int genus = -1;                 // (2 - euler) / 2 for a closed connected manifold; -1 otherwise.
  int unreferenced_vertices = 0;  // Vertices no face uses.
};

// `vertices` V x 3, `faces` F x 3 with indices in [0, V).
MeshTopology mesh_topology(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);

// True when two non-adjacent triangles intersect (CGAL::Polygon_mesh_processing::does_self_intersect).
// Requires a manifold mesh (throws varen::Error otherwise).
bool mesh_self_intersects(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);

}  // namespace varen::tools

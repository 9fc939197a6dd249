#pragma once
// One 1-to-4 midpoint subdivision step that keeps the original vertices as the index prefix:
// vertices [0, V) are the input vertices unchanged, vertex V + e is the midpoint of edge e, with
// edges numbered in order of first appearance while walking the faces in order (deterministic).

#include <Eigen/Core>
#include <vector>

namespace varen::tools {

struct Subdivision {
  Eigen::MatrixX3d vertices;        // (V + E) x 3; the first V rows are the input vertices.
  Eigen::MatrixX3i faces;           // 4F x 3; face 4f + k is the k-th child of input face f.
  Eigen::MatrixX2i edge_endpoints;  // E x 2: the input vertices whose midpoint is vertex V + e.
};

// `faces` F x 3 over `vertices` V x 3. Orientation is preserved.
Subdivision subdivide_midpoints(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);

}  // namespace varen::tools

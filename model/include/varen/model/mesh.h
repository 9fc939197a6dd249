#pragma once
// A triangle mesh as the toolkit passes it around: posed model instances, registrations,
// scans that come with faces. Plain arrays, no topology: every face of the file is kept, even
// non-manifold ones (scanner exports often have them), and vertex order is the file's order.

#include <Eigen/Core>
#include <map>
#include <string>

namespace varen::model {

using ColorMatrix = Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>;

struct TriangleMesh {
  Eigen::MatrixX3d vertices;  // V x 3 positions (metres).
  Eigen::MatrixX3i faces;     // F x 3 vertex indices, counter-clockwise seen from outside; may be 0 rows.
  Eigen::MatrixX3d normals;   // V x 3 per-vertex unit normals, or 0 rows.
  ColorMatrix colors;         // V x 3 RGB (0..255), or 0 rows.
  // Named per-vertex scalars (e.g. "displacement", "confidence"), each with V entries. Written to
  // PLY as float properties of the vertex element, read back from any extra scalar vertex property.
  std::map<std::string, Eigen::VectorXd> vertex_properties;

  int num_vertices() const { return static_cast<int>(vertices.rows()); }
  int num_faces() const { return static_cast<int>(faces.rows()); }
  bool has_normals() const { return normals.rows() > 0; }
  bool has_colors() const { return colors.rows() > 0; }
};

// Throws varen::Error naming `source` when a vertex or normal is NaN or infinite, a face index is
// outside [0, V), or an optional array (normals, colours, a property) does not have V rows.
void validate_mesh(const TriangleMesh& mesh, const std::string& source);

}  // namespace varen::model

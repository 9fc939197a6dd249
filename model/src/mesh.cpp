#include "varen/model/mesh.h"

#include "varen/model/error.h"

namespace varen::model {

void validate_mesh(const TriangleMesh& mesh, const std::string& source) {
  const Eigen::Index V = mesh.vertices.rows();
  for (Eigen::Index v = 0; v < V; ++v)
    if (!mesh.vertices.row(v).allFinite())
      throw file_error(source, "vertex " + std::to_string(v) + " has a NaN or infinite coordinate");
  if (mesh.faces.rows() > 0 && (mesh.faces.minCoeff() < 0 || mesh.faces.maxCoeff() >= V)) {
    for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
      for (int c = 0; c < 3; ++c)
        if (mesh.faces(f, c) < 0 || mesh.faces(f, c) >= V)
          throw file_error(source, "face " + std::to_string(f) + " has vertex index " +
                                       std::to_string(mesh.faces(f, c)) + " outside [0, " + std::to_string(V) + ")");
  }
  if (mesh.normals.rows() != 0 && mesh.normals.rows() != V)
    throw file_error(source,
                     "has " + std::to_string(mesh.normals.rows()) + " normals for " + std::to_string(V) + " vertices");
  if (mesh.normals.rows() == V && !mesh.normals.allFinite()) throw file_error(source, "has NaN or infinite normals");
  if (mesh.colors.rows() != 0 && mesh.colors.rows() != V)
    throw file_error(source,
                     "has " + std::to_string(mesh.colors.rows()) + " colours for " + std::to_string(V) + " vertices");
  for (const auto& [name, values] : mesh.vertex_properties)
    if (values.size() != V)
      throw file_error(source, "vertex property '" + name + "' has " + std::to_string(values.size()) + " values for " +
                                   std::to_string(V) + " vertices");
}

}  // namespace varen::model

// OBJ and OFF written by hand rather than through OpenMesh: its writers need the arrays copied
// into a half-edge mesh, which drops non-manifold faces, and add nothing for triangle soups.

#include <charconv>

#include "mesh_writers.h"

namespace varen::model::detail {
namespace {

void append_float(std::string& out, double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof(text), static_cast<float>(value));
  out.append(text, result.ptr);
}

// "x y z\n" of one row.
void append_row(std::string& out, const Eigen::MatrixX3d& values, Eigen::Index row) {
  for (int c = 0; c < 3; ++c) {
    if (c > 0) out += ' ';
    append_float(out, values(row, c));
  }
  out += '\n';
}

}  // namespace

std::string format_obj(const TriangleMesh& mesh) {
  std::string out = "# varen (units: metres)\n";
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) {
    out += "v ";
    append_row(out, mesh.vertices, v);
  }
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    out += 'f';
    for (int c = 0; c < 3; ++c) out += ' ' + std::to_string(mesh.faces(f, c) + 1);
    out += '\n';
  }
  return out;
}

std::string format_off(const TriangleMesh& mesh) {
  std::string out = "OFF\n" + std::to_string(mesh.vertices.rows()) + " " + std::to_string(mesh.faces.rows()) + " 0\n";
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) append_row(out, mesh.vertices, v);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    out += "3 " + std::to_string(mesh.faces(f, 0)) + " " + std::to_string(mesh.faces(f, 1)) + " " +
           std::to_string(mesh.faces(f, 2)) + "\n";
  return out;
}

}  // namespace varen::model::detail

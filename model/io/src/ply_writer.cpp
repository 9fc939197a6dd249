// Our own PLY writer: OpenMesh's would need the arrays copied into a half-edge mesh (which drops
// non-manifold faces) and cannot write our named float vertex properties. This one writes the
// arrays as they are, and its bytes depend only on the mesh (no dates or library versions), so
// outputs of two runs compare equal byte for byte.

#include <charconv>
#include <cstring>
#include <set>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/float_range.h"
#include "varen/model/io/mesh_io.h"

namespace varen::model {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the binary PLY writer assumes a little-endian host");

class PlyBodyWriter {
 public:
  explicit PlyBodyWriter(bool binary) : binary_(binary) {}

  void add_float(double value) {
    const float single = static_cast<float>(value);
    if (binary_) return append_raw(single);
    separate();
    char text[32];
    // Shortest text that reads back to the same float: ascii and binary files hold equal values.
    const auto result = std::to_chars(text, text + sizeof(text), single);
    out_.append(text, result.ptr);
  }
  template <typename Integer>
  void add_integer(Integer value) {
    if (binary_) return append_raw(value);
    separate();
    out_ += std::to_string(static_cast<long long>(value));
  }
  void end_item() {
    if (!binary_) out_ += '\n';
    first_ = true;
  }
  std::string& text() { return out_; }

 private:
  template <typename T>
  void append_raw(T value) {
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    out_.append(raw, sizeof(T));
  }
  void separate() {
    if (!first_) out_ += ' ';
    first_ = false;
  }
  bool binary_;
  bool first_ = true;
  std::string out_;
};

void check_property_names(const TriangleMesh& mesh, const std::string& path) {
  static const std::set<std::string> reserved = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "alpha"};
  for (const auto& entry : mesh.vertex_properties) {
    const std::string& name = entry.first;
    const bool bad_characters = name.empty() || name.find_first_of(" \t\r\n") != std::string::npos;
    if (bad_characters || reserved.count(name))
      throw file_error(path, "vertex property name '" + name +
                                 "' cannot be written to PLY (empty, contains whitespace, or is "
                                 "one of x, y, z, nx, ny, nz, red, green, blue, alpha)");
  }
}

}  // namespace

void write_mesh_ply(const std::string& path, const TriangleMesh& mesh, bool binary, Units units) {
  validate_mesh(mesh, path);
  check_property_names(mesh, path);
  if (units == Units::Auto) throw file_error(path, "PLY output units must be m or mm, not auto");
  const Eigen::MatrixX3d vertices = (units == Units::Millimetres ? 1000.0 : 1.0) * mesh.vertices;
  check_float_coordinates(vertices, path, "vertex");
  std::string header = "ply\n";
  header += binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  header += std::string("comment varen (units: ") + (units == Units::Millimetres ? "millimetres" : "metres") + ")\n";
  header += "element vertex " + std::to_string(mesh.num_vertices()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (mesh.has_normals()) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (mesh.has_colors()) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& entry : mesh.vertex_properties) header += "property float " + entry.first + "\n";
  header += "element face " + std::to_string(mesh.num_faces()) + "\n";
  header += "property list uchar int vertex_indices\n";
  header += "end_header\n";

  std::vector<const Eigen::VectorXd*> properties;
  for (const auto& entry : mesh.vertex_properties) properties.push_back(&entry.second);
  PlyBodyWriter body(binary);
  // Binary sizes; ascii needs about twice as much and grows the buffer itself.
  const size_t vertex_bytes = 12 + (mesh.has_normals() ? 12 : 0) + (mesh.has_colors() ? 3 : 0) + 4 * properties.size();
  body.text().reserve(header.size() + vertex_bytes * static_cast<size_t>(mesh.num_vertices()) +
                      13 * static_cast<size_t>(mesh.num_faces()));
  body.text() += header;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    for (int c = 0; c < 3; ++c) body.add_float(vertices(v, c));
    if (mesh.has_normals())
      for (int c = 0; c < 3; ++c) body.add_float(mesh.normals(v, c));
    if (mesh.has_colors())
      for (int c = 0; c < 3; ++c) body.add_integer(mesh.colors(v, c));
    for (const Eigen::VectorXd* values : properties) body.add_float((*values)[v]);
    body.end_item();
  }
  for (int f = 0; f < mesh.num_faces(); ++f) {
    body.add_integer(static_cast<unsigned char>(3));
    for (int c = 0; c < 3; ++c) body.add_integer(static_cast<std::int32_t>(mesh.faces(f, c)));
    body.end_item();
  }
  write_file_atomically(path, body.text());
}

}  // namespace varen::model

#include "varen/model/io/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "mesh_readers.h"
#include "mesh_writers.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/file_extension.h"
#include "varen/model/io/float_range.h"

namespace varen::model {

TriangleMesh read_mesh(const std::string& path, Units units) {
  const std::string extension = lower_extension(path);
  if (extension != ".ply" && extension != ".obj" && extension != ".off")
    throw file_error(path, "unsupported mesh extension '" + extension + "' (expected .ply, .obj or .off)");
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw file_error(path, "no such file");
  if (!std::filesystem::is_regular_file(path, error)) throw file_error(path, "is not a regular file");
  TriangleMesh mesh = extension == ".ply" ? detail::parse_ply(read_file(path), path) : detail::read_mesh_openmesh(path);
  validate_mesh(mesh, path);
  const double scale = metres_per_unit(units, mesh.vertices);
  if (scale != 1.0) mesh.vertices *= scale;
  return mesh;
}

void check_mesh_extension(const std::string& path) {
  const std::string extension = lower_extension(path);
  if (extension != ".ply" && extension != ".obj" && extension != ".off")
    throw file_error(path, "unsupported mesh output extension '" + extension + "' (expected .ply, .obj or .off)");
}

void write_mesh(const std::string& path, const TriangleMesh& mesh) {
  check_mesh_extension(path);
  const std::string extension = lower_extension(path);
  if (extension == ".ply") return write_mesh_ply(path, mesh);
  validate_mesh(mesh, path);
  check_float_coordinates(mesh.vertices, path, "vertex");
  write_file_atomically(path, extension == ".obj" ? detail::format_obj(mesh) : detail::format_off(mesh));
}

}  // namespace varen::model

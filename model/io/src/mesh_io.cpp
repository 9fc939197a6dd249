#include "varen/model/io/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "mesh_readers.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/file_extension.h"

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

}  // namespace varen::model

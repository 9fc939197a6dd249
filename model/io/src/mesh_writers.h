#pragma once
// The text formats behind write_mesh (internal to varen_model_io). Each returns the whole file
// for a mesh that passed validate_mesh and check_float_coordinates; coordinates are written as
// the shortest text that reads back to the same float, like the ascii PLY.

#include <string>

#include "varen/model/mesh.h"

namespace varen::model::detail {

// Positions and faces only: normals, colours and vertex properties are PLY's.
// Wavefront OBJ: a "# varen (units: metres)" comment, "v x y z" lines, then 1-based "f a b c".
std::string format_obj(const TriangleMesh& mesh);
// OFF: the "OFF" line, the counts, the vertices, then "3 a b c" faces.
std::string format_off(const TriangleMesh& mesh);

}  // namespace varen::model::detail

#pragma once
// Format readers behind read_mesh (internal to varen_model). Each returns the mesh in file
// units, not yet validated; read_mesh converts units and validates.

#include <string>

#include "varen/model/mesh.h"

namespace varen::model::detail {

// `bytes` is the whole file; `path` names it in errors.
TriangleMesh parse_ply(const std::string& bytes, const std::string& path);
// OBJ and OFF through OpenMesh's readers.
TriangleMesh read_mesh_openmesh(const std::string& path);

}  // namespace varen::model::detail

#pragma once
// The area of a triangle mesh's surface.

#include "varen/model/mesh.h"

namespace varen::model {

// Sum of the triangle areas of `mesh` (square metres when the vertices are in metres). Faces must
// index vertices of the mesh (model::validate_mesh checks it).
double surface_area(const TriangleMesh& mesh);

}  // namespace varen::model

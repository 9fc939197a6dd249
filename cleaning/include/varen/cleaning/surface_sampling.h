#pragma once
// Uniform random points on a triangle mesh's surface.

#include "varen/model/mesh.h"
#include "varen/model/point_cloud.h"

namespace varen::cleaning {

// `count` points drawn independently and uniformly by area over the faces of `mesh` (triangles
// chosen with probability proportional to their area, then uniform barycentric coordinates).
// Normals: the barycentric blend of the vertex normals, renormalised, when the mesh has them,
// otherwise the face normal (right-hand rule on the face's corner order). Colours: the rounded
// blend of the vertex colours when present. Deterministic for a given `seed`.
// A mesh without faces or with zero total area gives an empty cloud.
model::PointCloud sample_mesh_surface(const model::TriangleMesh& mesh, int count, unsigned seed = 0);

}  // namespace varen::cleaning

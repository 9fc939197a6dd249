#pragma once
// Reading and writing triangle meshes.
//
// Read: PLY (ascii, binary little- and big-endian), OBJ and OFF, chosen by the file extension
// (case-insensitive). Polygons with more than three corners are split into a fan of triangles
// around their first corner. PLY reads x/y/z, nx/ny/nz, red/green/blue (uchar, or float in 0..1)
// and keeps every other scalar vertex property in TriangleMesh::vertex_properties; other
// elements (edges, materials) are skipped. OBJ and OFF go through OpenMesh's readers.
// Write: PLY only, binary little-endian by default; the bytes depend only on the mesh.

#include <string>

#include "varen/model/io/units.h"
#include "varen/model/mesh.h"

namespace varen::model {

// Reads the mesh at `path` and converts its coordinates to metres under `units`. The result has
// passed validate_mesh. Throws varen::Error naming the file: missing or unreadable file, an
// unsupported extension, a malformed header, a truncated body, a face index out of range, or
// a NaN / infinite coordinate.
TriangleMesh read_mesh(const std::string& path, Units units = Units::Metres);

// Writes `mesh` as PLY at `path` atomically (never a partial file): coordinates, normals and
// vertex properties as float, colours as uchar, faces as a uchar-counted int list.
// Throws varen::Error when the mesh fails validate_mesh or the file cannot be written.
void write_mesh_ply(const std::string& path, const TriangleMesh& mesh, bool binary = true);

}  // namespace varen::model

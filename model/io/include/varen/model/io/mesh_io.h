#pragma once
// Reading and writing triangle meshes.
//
// Read: PLY (ascii, binary little- and big-endian), OBJ and OFF, chosen by the file extension
// (case-insensitive). Polygons with more than three corners are split into a fan of triangles
// around their first corner. PLY reads x/y/z, nx/ny/nz, red/green/blue (uchar, or float in 0..1)
// and keeps every other scalar vertex property in TriangleMesh::vertex_properties; other
// elements (edges, materials) are skipped. OBJ and OFF go through OpenMesh's readers.
// Write: PLY (binary little-endian by default: everything a TriangleMesh holds), OBJ and OFF
// (ascii: positions and faces), coordinates as float; the bytes depend only on the mesh. A writer
// refuses a coordinate beyond the float range (model/io/float_range.h) rather than write infinity.

#include <string>

#include "varen/model/io/units.h"
#include "varen/model/mesh.h"

namespace varen::model {

// Reads the mesh at `path` and converts its coordinates to metres under `units`. The result has
// passed validate_mesh. Throws varen::Error naming the file: missing or unreadable file, an
// unsupported extension, a malformed header, a truncated body, a face index out of range, or
// a NaN / infinite coordinate.
TriangleMesh read_mesh(const std::string& path, Units units = Units::Metres);

// Writes `mesh` (metres) as PLY at `path` atomically (never a partial file): coordinates, normals
// and vertex properties as float, colours as uchar, faces as a uchar-counted int list. `units`
// (Metres or Millimetres) are the units of the file: coordinates are scaled to them and the header
// comment names them. Throws varen::Error naming the path when the mesh fails validate_mesh, a
// written coordinate is not a finite float, `units` is Auto, or the file cannot be written;
// nothing is written then.
void write_mesh_ply(const std::string& path, const TriangleMesh& mesh, bool binary = true, Units units = Units::Metres);

// Throws varen::Error naming `path` unless its extension is one write_mesh writes (.ply, .obj,
// .off, case-insensitive): lets a command refuse an output name before it starts working.
void check_mesh_extension(const std::string& path);

// Writes `mesh` (metres) atomically in the format of the extension of `path`: binary PLY, OBJ or
// OFF. Throws varen::Error naming the path for any other extension and as write_mesh_ply does.
void write_mesh(const std::string& path, const TriangleMesh& mesh);

}  // namespace varen::model

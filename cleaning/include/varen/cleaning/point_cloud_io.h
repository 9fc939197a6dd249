#pragma once
// Reading and writing scans as point sets.
//
// Read: PLY, OBJ, OFF (through varen::model::read_mesh: positions, normals, colours) and PCD
// (PCL's reader: fields x y z, optionally normal_x normal_y normal_z and rgb or rgba), chosen by
// the extension (case-insensitive). A PCD's VIEWPOINT is not applied: points stay in the frame
// they are stored in. Write: PLY (binary little-endian by default) and PCD (binary by default),
// atomically, with positions and normals as float; a coordinate beyond the float range is refused
// rather than written as infinity. OBJ and OFF are not written: they hold no normals.

#include <string>

#include "varen/model/io/units.h"
#include "varen/model/point_cloud.h"

namespace varen::cleaning {

// What a scan file with faces (a scanner's mesh export) turns into.
enum class ScanFaces {
  // The vertices are the points: they are what the scanner measured. Faces are dropped.
  Ignore,
  // `surface_samples` points drawn uniformly over the surface area instead, with the
  // interpolated vertex normals (or the face normals) and interpolated colours. Use it when the
  // vertices are very unevenly spread (decimated exports with long thin triangles).
  Sample,
};

struct PointCloudReadOptions {
  // Units of the file's coordinates; converted to metres on read. Auto: millimetres when the
  // bounding-box diagonal exceeds 20 (model/units.h).
  model::Units units = model::Units::Auto;
  // Faces of PLY / OBJ / OFF files; files without faces are read as their vertices either way.
  ScanFaces faces = ScanFaces::Ignore;
  // Number of points drawn with ScanFaces::Sample.
  int surface_samples = 100000;
  // Seed of the surface sampling: the same file, options and seed give the same points.
  unsigned seed = 0;
};

// Reads the scan at `path`. An empty scan (zero points) is returned as an empty cloud: callers
// decide whether that is an error. Throws varen::Error naming the file when it is missing, has an
// unsupported extension, is not a point set (no x, y, z), is truncated or corrupt, or holds a NaN
// or infinite coordinate or normal.
model::PointCloud read_point_cloud(const std::string& path, const PointCloudReadOptions& options = {});
model::PointCloud read_point_cloud(const std::string& path, model::Units units);

// Write `cloud` (metres) atomically. Throw varen::Error naming the path when the cloud fails
// validate_point_cloud, a coordinate is not a finite float, or the file cannot be written; nothing
// is written then.
void write_point_cloud_ply(const std::string& path, const model::PointCloud& cloud, bool binary = true);
void write_point_cloud_pcd(const std::string& path, const model::PointCloud& cloud, bool binary = true);
// Throws varen::Error naming `path` unless its extension is one write_point_cloud writes (.ply or
// .pcd, case-insensitive): lets a command refuse an output name before it starts working.
void check_point_cloud_extension(const std::string& path);
// Either of the two, binary, chosen by the extension of `path` (.ply or .pcd, case-insensitive).
// Throws varen::Error naming the path for any other extension.
void write_point_cloud(const std::string& path, const model::PointCloud& cloud);

}  // namespace varen::cleaning

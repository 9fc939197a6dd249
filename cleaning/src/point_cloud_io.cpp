#include "varen/cleaning/point_cloud_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "pcd_io.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/model/io/file_extension.h"
#include "varen/model/io/float_range.h"
#include "varen/model/io/mesh_io.h"

namespace varen::cleaning {
namespace {

using model::lower_extension;

model::PointCloud cloud_from_mesh_vertices(model::TriangleMesh mesh) {
  model::PointCloud cloud;
  cloud.points = std::move(mesh.vertices);
  cloud.normals = std::move(mesh.normals);
  cloud.colors = std::move(mesh.colors);
  return cloud;
}

}  // namespace

model::PointCloud read_point_cloud(const std::string& path, const PointCloudReadOptions& options) {
  const std::string extension = lower_extension(path);
  if (extension == ".pcd") {
    std::error_code error;
    if (!std::filesystem::exists(path, error)) throw file_error(path, "no such file");
    if (!std::filesystem::is_regular_file(path, error)) throw file_error(path, "is not a regular file");
    model::PointCloud cloud = detail::read_pcd(path);
    model::validate_point_cloud(cloud, path);
    const double scale = model::metres_per_unit(options.units, cloud.points);
    if (scale != 1.0) cloud.points *= scale;
    return cloud;
  }
  if (extension != ".ply" && extension != ".obj" && extension != ".off")
    throw file_error(path, "unsupported scan extension '" + extension + "' (expected .ply, .obj, .off or .pcd)");
  model::TriangleMesh mesh = model::read_mesh(path, options.units);
  if (options.faces == ScanFaces::Sample && mesh.num_faces() > 0)
    return sample_mesh_surface(mesh, options.surface_samples, options.seed);
  return cloud_from_mesh_vertices(std::move(mesh));
}

model::PointCloud read_point_cloud(const std::string& path, model::Units units) {
  PointCloudReadOptions options;
  options.units = units;
  return read_point_cloud(path, options);
}

void write_point_cloud_ply(const std::string& path, const model::PointCloud& cloud, bool binary) {
  model::validate_point_cloud(cloud, path);
  model::check_float_coordinates(cloud.points, path, "point");
  model::TriangleMesh mesh;
  mesh.vertices = cloud.points;
  mesh.normals = cloud.normals;
  mesh.colors = cloud.colors;
  model::write_mesh_ply(path, mesh, binary);
}

void write_point_cloud_pcd(const std::string& path, const model::PointCloud& cloud, bool binary) {
  model::validate_point_cloud(cloud, path);
  model::check_float_coordinates(cloud.points, path, "point");
  detail::write_pcd(path, cloud, binary);
}

void check_point_cloud_extension(const std::string& path) {
  const std::string extension = lower_extension(path);
  if (extension != ".ply" && extension != ".pcd")
    throw file_error(path, "unsupported point cloud output extension '" + extension + "' (expected .ply or .pcd)");
}

void write_point_cloud(const std::string& path, const model::PointCloud& cloud) {
  check_point_cloud_extension(path);
  if (lower_extension(path) == ".pcd") return write_point_cloud_pcd(path, cloud);
  write_point_cloud_ply(path, cloud);
}

}  // namespace varen::cleaning

#include "varen/cleaning/surface_sampling.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace varen::cleaning {

model::PointCloud sample_mesh_surface(const model::TriangleMesh& mesh, int count, unsigned seed) {
  model::PointCloud cloud;
  const int F = mesh.num_faces();
  std::vector<double> cumulative_area(static_cast<size_t>(F));
  double total = 0.0;
  for (int f = 0; f < F; ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative_area[static_cast<size_t>(f)] = total;
  }
  if (count <= 0 || !(total > 0.0)) {
    cloud.points.resize(0, 3);
    return cloud;
  }

  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  cloud.points.resize(count, 3);
  cloud.normals.resize(count, 3);
  if (mesh.has_colors()) cloud.colors.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    const double target = uniform(random) * total;
    const auto found = std::upper_bound(cumulative_area.begin(), cumulative_area.end(), target);
    const int f = static_cast<int>(std::min<std::ptrdiff_t>(found - cumulative_area.begin(), F - 1));
    // sqrt of one uniform makes the barycentric coordinates uniform over the triangle.
    const double r1 = std::sqrt(uniform(random)), r2 = uniform(random);
    const Eigen::Vector3d weights(1.0 - r1, r1 * (1.0 - r2), r1 * r2);
    Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero(), color = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      point += weights[k] * mesh.vertices.row(v).transpose();
      if (mesh.has_normals()) normal += weights[k] * mesh.normals.row(v).transpose();
      if (mesh.has_colors()) color += weights[k] * mesh.colors.row(v).transpose().cast<double>();
    }
    if (!mesh.has_normals() || normal.norm() == 0.0) {
      const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
      normal = (mesh.vertices.row(mesh.faces(f, 1)).transpose() - a)
                   .cross(mesh.vertices.row(mesh.faces(f, 2)).transpose() - a);
    }
    cloud.points.row(i) = point.transpose();
    cloud.normals.row(i) = normal.normalized().transpose();
    if (mesh.has_colors())
      for (int c = 0; c < 3; ++c)
        cloud.colors(i, c) = static_cast<unsigned char>(std::lround(std::clamp(color[c], 0.0, 255.0)));
  }
  return cloud;
}

}  // namespace varen::cleaning

#include "varen/cleaning/normal_estimation.h"

#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>

#include "pcl_bridge.h"
#include "varen/model/error.h"
#include "varen/model/parallel_for.h"
#include "voxel_grid.h"

namespace varen::cleaning {

Eigen::MatrixX3d estimate_normals(const model::PointCloud& points, const model::PointCloud& surface,
                                  const NormalOptions& options, int threads) {
  if (surface.size() < 3)
    throw Error("normal estimation needs at least 3 surface points, got " + std::to_string(surface.size()));
  const int n = static_cast<int>(points.size());
  Eigen::MatrixX3d normals(n, 3);
  if (n == 0) return normals;

  auto query = detail::to_pcl(points.points);
  auto reference = detail::to_pcl(surface.points);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(reference);
  const int k = std::min<int>(options.neighbours, static_cast<int>(surface.size()));

  // Orientation centroids from a coarse grid of the surface, summed over the 3 x 3 x 3 cells
  // around the point's cell (reaching 2/3 to 4/3 of `orientation_radius` from the point along
  // each axis): a ball query per point would cost more than the normals themselves.
  const double cell = options.orientation_radius * 2.0 / 3.0;
  const detail::VoxelGrid coarse(surface.points, cell);
  model::parallel_for(n, threads, [&](int i) {
    const Eigen::Vector3d p = points.points.row(i).transpose();
    const Eigen::Vector3i c = (p / cell).array().floor().cast<int>();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double weight = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int id = coarse.find(c + Eigen::Vector3i(dx, dy, dz));
          if (id < 0) continue;
          centre += coarse.count(id) * coarse.centroids().row(id).transpose();
          weight += coarse.count(id);
        }
    Eigen::Vector3d outward = weight > 0 ? Eigen::Vector3d(p - centre / weight) : Eigen::Vector3d::UnitZ();
    if (!(outward.norm() > 0)) outward = Eigen::Vector3d::UnitZ();
    // PCL's plane fit per point, on our own threads: NormalEstimationOMP's idle OpenMP workers
    // spin and take the second core from the rest of the pipeline.
    std::vector<int> neighbours(static_cast<std::size_t>(k));
    std::vector<float> neighbour_d2(static_cast<std::size_t>(k));
    tree.nearestKSearch((*query)[static_cast<std::size_t>(i)], k, neighbours, neighbour_d2);
    Eigen::Vector4f plane;
    float curvature = 0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    if (pcl::computePointNormal(*reference, neighbours, plane, curvature)) normal = plane.head<3>().cast<double>();
    if (!normal.allFinite() || !(normal.norm() > 0)) normal = outward;
    normal.normalize();
    if (normal.dot(outward) < 0) normal = -normal;
    normals.row(i) = normal.transpose();
  });
  return normals;
}

}  // namespace varen::cleaning

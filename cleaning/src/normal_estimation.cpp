#include "varen/cleaning/normal_estimation.h"

#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "parallel.h"
#include "pcl_bridge.h"
#include "varen/model/error.h"
#include "voxel_grid.h"

namespace varen::cleaning {

Eigen::MatrixX3d estimate_normals(const PointCloud& points, const PointCloud& surface, const NormalOptions& options) {
  if (surface.size() < 3)
    throw Error("normal estimation needs at least 3 surface points, got " + std::to_string(surface.size()));
  const int n = static_cast<int>(points.size());
  Eigen::MatrixX3d normals(n, 3);
  if (n == 0) return normals;

  auto query = detail::to_pcl(points.points);
  auto reference = detail::to_pcl(surface.points);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(
      static_cast<unsigned>(detail::resolve_threads(options.threads)));
  estimation.setInputCloud(query);
  estimation.setSearchSurface(reference);
  estimation.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  estimation.setKSearch(std::min<int>(options.neighbours, static_cast<int>(surface.size())));
  pcl::PointCloud<pcl::Normal> estimated;
  estimation.compute(estimated);

  // Orientation centroids from a coarse grid of the surface: thousands of raw points per ball
  // would cost more than the normals themselves.
  const detail::VoxelGrid coarse(surface.points, options.orientation_radius / 6);
  auto coarse_cloud = detail::to_pcl(coarse.centroids());
  pcl::KdTreeFLANN<pcl::PointXYZ> coarse_tree;
  coarse_tree.setInputCloud(coarse_cloud);
  detail::parallel_for(n, options.threads, [&](int i) {
    const Eigen::Vector3d p = points.points.row(i).transpose();
    std::vector<int> ids;
    std::vector<float> d2;
    coarse_tree.radiusSearch((*query)[static_cast<std::size_t>(i)], options.orientation_radius, ids, d2);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double weight = 0;
    for (int id : ids) {
      centre += coarse.count(id) * coarse.centroids().row(id).transpose();
      weight += coarse.count(id);
    }
    Eigen::Vector3d outward = weight > 0 ? Eigen::Vector3d(p - centre / weight) : Eigen::Vector3d::UnitZ();
    if (!(outward.norm() > 0)) outward = Eigen::Vector3d::UnitZ();
    const pcl::Normal& e = estimated[static_cast<std::size_t>(i)];
    Eigen::Vector3d normal(e.normal_x, e.normal_y, e.normal_z);
    if (!normal.allFinite() || !(normal.norm() > 0)) normal = outward;
    normal.normalize();
    if (normal.dot(outward) < 0) normal = -normal;
    normals.row(i) = normal.transpose();
  });
  return normals;
}

}  // namespace varen::cleaning

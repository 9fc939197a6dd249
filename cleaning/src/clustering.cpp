#include "varen/cleaning/clustering.h"

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <limits>
#include <numeric>

#include "pcl_bridge.h"
#include "varen/model/stopwatch.h"
#include "voxel_grid.h"

namespace varen::cleaning {

ClusterResult cluster_points(const model::PointCloud& cloud, const ClusterOptions& options) {
  const model::Stopwatch start;
  ClusterResult result;
  const int n = static_cast<int>(cloud.size());
  result.labels.assign(static_cast<std::size_t>(n), -1);
  if (n == 0) return result;

  const detail::VoxelGrid grid(cloud.points, options.voxel_size);
  auto centroids = detail::to_pcl(grid.centroids());
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(centroids);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(options.tolerance);
  extraction.setMinClusterSize(1);
  extraction.setMaxClusterSize(grid.num_voxels());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(centroids);
  std::vector<pcl::PointIndices> voxel_clusters;
  extraction.extract(voxel_clusters);

  std::vector<int> voxel_label(static_cast<std::size_t>(grid.num_voxels()), -1);
  for (std::size_t c = 0; c < voxel_clusters.size(); ++c)
    for (int v : voxel_clusters[c].indices) voxel_label[static_cast<std::size_t>(v)] = static_cast<int>(c);

  std::vector<ClusterSummary> summaries(voxel_clusters.size());
  for (auto& s : summaries) {
    s.min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    s.max = -s.min;
  }
  for (int i = 0; i < n; ++i) {
    const int c = voxel_label[static_cast<std::size_t>(grid.voxel_of(i))];
    auto& s = summaries[static_cast<std::size_t>(c)];
    ++s.points;
    s.min = s.min.cwiseMin(cloud.points.row(i).transpose());
    s.max = s.max.cwiseMax(cloud.points.row(i).transpose());
  }
  // Number clusters by decreasing point count (PCL orders them by voxel count).
  std::vector<int> order(summaries.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return summaries[static_cast<std::size_t>(a)].points > summaries[static_cast<std::size_t>(b)].points;
  });
  std::vector<int> rank(summaries.size());
  for (std::size_t r = 0; r < order.size(); ++r) rank[static_cast<std::size_t>(order[r])] = static_cast<int>(r);
  result.clusters.resize(summaries.size());
  for (std::size_t c = 0; c < summaries.size(); ++c) {
    ClusterSummary s = summaries[c];
    const double extent = (s.max - s.min).norm();
    s.horse_like = extent >= options.min_horse_extent && extent <= options.max_horse_extent;
    result.clusters[static_cast<std::size_t>(rank[c])] = s;
  }
  for (int i = 0; i < n; ++i)
    result.labels[static_cast<std::size_t>(i)] =
        rank[static_cast<std::size_t>(voxel_label[static_cast<std::size_t>(grid.voxel_of(i))])];
  for (std::size_t c = 0; c < result.clusters.size(); ++c)
    if (result.clusters[c].horse_like) {
      result.horse_cluster = static_cast<int>(c);
      break;
    }
  for (int i = 0; i < n; ++i)
    if (result.labels[static_cast<std::size_t>(i)] == result.horse_cluster && result.horse_cluster >= 0)
      result.kept.push_back(i);
  result.removed = n - static_cast<int>(result.kept.size());
  result.seconds = start.seconds();
  return result;
}

}  // namespace varen::cleaning

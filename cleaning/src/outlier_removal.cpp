#include "varen/cleaning/outlier_removal.h"

#include <pcl/filters/statistical_outlier_removal.h>

#include <algorithm>
#include <numeric>

#include "pcl_bridge.h"
#include "varen/model/stopwatch.h"
#include "voxel_grid.h"

namespace varen::cleaning {

namespace {

// Ascending indices of the rows of `points` that PCL's filter keeps.
std::vector<int> filter_indices(const Eigen::MatrixX3d& points, const OutlierOptions& options) {
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
  filter.setInputCloud(detail::to_pcl(points));
  filter.setMeanK(options.neighbours);
  filter.setStddevMulThresh(options.stddev_multiplier);
  pcl::Indices kept;
  filter.filter(kept);
  std::vector<int> out(kept.begin(), kept.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

OutlierResult remove_statistical_outliers(const model::PointCloud& cloud, const OutlierOptions& options) {
  const model::Stopwatch start;
  OutlierResult result;
  const int n = static_cast<int>(cloud.size());
  if (n <= options.neighbours || options.neighbours <= 0) {
    result.kept.resize(static_cast<std::size_t>(n));
    std::iota(result.kept.begin(), result.kept.end(), 0);
  } else if (options.voxel_size > 0) {
    const detail::VoxelGrid grid(cloud.points, options.voxel_size);
    std::vector<char> voxel_kept(static_cast<std::size_t>(grid.num_voxels()), 1);
    if (grid.num_voxels() > options.neighbours) {
      voxel_kept.assign(voxel_kept.size(), 0);
      for (int v : filter_indices(grid.centroids(), options)) voxel_kept[static_cast<std::size_t>(v)] = 1;
    }
    for (int i = 0; i < n; ++i)
      if (voxel_kept[static_cast<std::size_t>(grid.voxel_of(i))]) result.kept.push_back(i);
  } else {
    result.kept = filter_indices(cloud.points, options);
  }
  result.removed = n - static_cast<int>(result.kept.size());
  result.seconds = start.seconds();
  return result;
}

}  // namespace varen::cleaning

#include "varen/cleaning/outlier_removal.h"

#include <pcl/filters/statistical_outlier_removal.h>

#include <chrono>
#include <numeric>

#include "pcl_bridge.h"

namespace varen::cleaning {

OutlierResult remove_statistical_outliers(const PointCloud& cloud, const OutlierOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  OutlierResult result;
  const int n = static_cast<int>(cloud.size());
  if (n <= options.neighbours || options.neighbours <= 0) {
    result.kept.resize(static_cast<std::size_t>(n));
    std::iota(result.kept.begin(), result.kept.end(), 0);
  } else {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
    filter.setInputCloud(detail::to_pcl(cloud.points));
    filter.setMeanK(options.neighbours);
    filter.setStddevMulThresh(options.stddev_multiplier);
    pcl::Indices kept;
    filter.filter(kept);
    result.kept.assign(kept.begin(), kept.end());
    std::sort(result.kept.begin(), result.kept.end());
  }
  result.removed = n - static_cast<int>(result.kept.size());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace varen::cleaning

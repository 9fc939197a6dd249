#pragma once
// Statistical outlier removal (PCL StatisticalOutlierRemoval): a point goes when its mean
// distance to its `neighbours` nearest neighbours exceeds the mean of that quantity over the
// cloud by more than `stddev_multiplier` standard deviations.

#include <vector>

#include "varen/cleaning/point_cloud.h"

namespace varen::cleaning {

struct OutlierOptions {
  // Neighbours per point. Small values follow the local density; large ones smooth it.
  int neighbours = 8;
  // Threshold in standard deviations of the mean neighbour distance. Lower removes more, and
  // starts eating sparse but real surfaces (grazing-angle patches, ear tips) below about 2.
  double stddev_multiplier = 3.0;
};

struct OutlierResult {
  std::vector<int> kept;  // Ascending indices of the input points that remain.
  int removed = 0;
  double seconds = 0.0;
};

// Never throws on content; clouds with no more points than `neighbours` are kept whole.
OutlierResult remove_statistical_outliers(const PointCloud& cloud, const OutlierOptions& options = {});

}  // namespace varen::cleaning

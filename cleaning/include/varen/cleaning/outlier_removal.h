#pragma once
// Statistical outlier removal (PCL StatisticalOutlierRemoval): a point goes when its mean
// distance to its `neighbours` nearest neighbours exceeds the mean of that quantity over the
// cloud by more than `stddev_multiplier` standard deviations.
//
// For speed the filter can run on the centroids of a voxel grid (`voxel_size` > 0), each point
// taking its voxel's verdict: a stray point far from the surface sits alone in its voxel, whose
// centroid is then as far from the others as the point itself.

#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::cleaning {

struct OutlierOptions {
  // Neighbours per point. Small values follow the local density; large ones smooth it.
  int neighbours = 8;
  // Threshold in standard deviations of the mean neighbour distance. Lower removes more and eats
  // sparse but real surfaces (grazing-angle patches, hooves): the spread is the horse's own once
  // the handler is gone, and at 3 the filter took 1.4% of the horse and 8% of the hooves of
  // 60k-point frames. 5 keeps >= 99.5% of the horse and >= 98% of the hooves at 60k and 200k
  // points while removing 95-97% of the scanner's outliers (docs/BENCHMARKS.md, "Cleaning").
  double stddev_multiplier = 5.0;
  // Edge (metres) of the voxels the filter runs on; 0: on every point. About the scan's point
  // spacing or a little more: outliers closer to the surface than that are harmless noise.
  double voxel_size = 0.015;
};

struct OutlierResult {
  std::vector<int> kept;  // Ascending indices of the input points that remain.
  int removed = 0;
  double seconds = 0.0;
};

// Never throws on content; clouds with no more points than `neighbours` are kept whole.
OutlierResult remove_statistical_outliers(const model::PointCloud& cloud, const OutlierOptions& options = {});

}  // namespace varen::cleaning

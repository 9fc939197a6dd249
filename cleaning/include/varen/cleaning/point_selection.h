#pragma once
// Subsets of a point cloud by index, as every cleaning step reports what it kept.

#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::cleaning {

// The rows `indices` of `cloud` (positions, and normals / colours when present), in that order.
// Indices must lie in [0, cloud.size()).
model::PointCloud select_points(const model::PointCloud& cloud, const std::vector<int>& indices);

// `outer[inner[i]]` for every i: maps indices into a subset back to the set it was taken from.
std::vector<int> compose_indices(const std::vector<int>& outer, const std::vector<int>& inner);

}  // namespace varen::cleaning

#pragma once
// Resampling to exactly N points spread evenly over the surface (voxel-stratified).
//
// The voxel edge is searched so that at least N voxels are occupied (occupied voxels of a
// surface scale as area / edge^2); each voxel contributes the point nearest its centroid, and the
// surplus voxels are dropped by a seeded shuffle. Dense and sparse regions of the scan end up
// with the same point density, and the result depends only on the input and the seed.

#include <cstdint>
#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::cleaning {

struct ResampleOptions {
  // Points wanted. Registration cost grows linearly with it; 20000 resolves ears and hooves.
  int points = 20000;
  // Seed of the shuffle that drops surplus voxels.
  std::uint64_t seed = 0;
  // Stop the voxel search when the occupied count is within this fraction above `points`.
  double tolerance = 0.05;
  int max_iterations = 12;
};

struct ResampleResult {
  std::vector<int> kept;    // Indices of the input points chosen, ascending; exactly `points`.
  double voxel_size = 0.0;  // Voxel edge used (metres).
  int occupied_voxels = 0;  // Voxels occupied at that edge (>= points).
  double seconds = 0.0;
};

// Throws varen::Error when the cloud has fewer than `points` points (no way to produce N
// distinct points) or `points` is not positive.
ResampleResult resample_evenly(const model::PointCloud& cloud, const ResampleOptions& options = {});

}  // namespace varen::cleaning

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
  // A cloud of fewer than `points` points: false throws, true keeps every point (a batch run
  // registers such a scan and flags it, rather than losing the frame).
  bool allow_fewer = false;
};

struct ResampleResult {
  std::vector<int> kept;    // Indices of the input points chosen, ascending; exactly `points`
                            // (every point when allow_fewer and the cloud has fewer).
  double voxel_size = 0.0;  // Voxel edge used (metres).
  int occupied_voxels = 0;  // Voxels occupied at that edge (>= points).
  double seconds = 0.0;
};

// Throws varen::Error when the cloud has fewer than `points` points (no way to produce N
// distinct points) unless options.allow_fewer, or when `points` is not positive.
ResampleResult resample_evenly(const model::PointCloud& cloud, const ResampleOptions& options = {});

}  // namespace varen::cleaning

#include "varen/cleaning/resampling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <random>

#include "varen/model/error.h"
#include "varen/model/option_error.h"
#include "varen/model/stopwatch.h"
#include "voxel_grid.h"

namespace varen::cleaning {

ResampleResult resample_evenly(const model::PointCloud& cloud, const ResampleOptions& options) {
  const model::Stopwatch start;
  const int n = static_cast<int>(cloud.size());
  if (options.points <= 0)
    throw Error("resampling: the number of points must be positive, got " + std::to_string(options.points));
  if (n < options.points && !options.allow_fewer)
    throw OptionError(Error("only " + std::to_string(n) + " points are left after cleaning, fewer than the " +
                            std::to_string(options.points) + " requested"),
                      "points");
  ResampleResult result;
  if (n <= options.points) {
    result.kept.resize(static_cast<std::size_t>(n));
    std::iota(result.kept.begin(), result.kept.end(), 0);
    result.occupied_voxels = n;
    result.seconds = start.seconds();
    return result;
  }

  // Start from the edge a flat surface patch of the bounding box's size would need.
  const Eigen::Vector3d extent = cloud.points.colwise().maxCoeff() - cloud.points.colwise().minCoeff();
  double edge = std::max(extent.norm(), 1e-6) / std::sqrt(static_cast<double>(options.points));
  // Edges at or above `too_coarse` occupy fewer than N voxels; `best` occupies at least N.
  double too_coarse = std::numeric_limits<double>::infinity();
  std::optional<detail::VoxelGrid> best;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    detail::VoxelGrid grid(cloud.points, edge);
    const int occupied = grid.num_voxels();
    if (occupied >= options.points) {
      if (!best || occupied < best->num_voxels()) best.emplace(std::move(grid));
      if (occupied <= options.points * (1.0 + options.tolerance)) break;
    } else {
      too_coarse = std::min(too_coarse, edge);
    }
    // Occupied voxels scale as 1 / edge^2 on a surface; aim a little above the target.
    double next = edge * std::sqrt(static_cast<double>(occupied) / (options.points * (1.0 + options.tolerance / 2)));
    const double fine_enough = best ? best->voxel_size() : 0.0;
    if (next >= too_coarse || next <= fine_enough)
      next = std::isfinite(too_coarse) ? 0.5 * (fine_enough + too_coarse) : 2.0 * edge;
    edge = next;
  }
  if (!best) {
    // Every point in its own voxel: the edge far below the point spacing.
    best.emplace(cloud.points, edge * 1e-3);
    if (best->num_voxels() < options.points)
      throw Error("resampling: the cloud has only " + std::to_string(best->num_voxels()) +
                  " distinct positions, fewer than the " + std::to_string(options.points) + " requested");
  }
  const detail::VoxelGrid& grid = *best;
  std::vector<int> representative(static_cast<std::size_t>(grid.num_voxels()));
  for (int v = 0; v < grid.num_voxels(); ++v) {
    const Eigen::Vector3d centre = grid.centroids().row(v).transpose();
    double closest = std::numeric_limits<double>::infinity();
    for (int m = grid.member_offsets()[static_cast<std::size_t>(v)];
         m < grid.member_offsets()[static_cast<std::size_t>(v) + 1]; ++m) {
      const int i = grid.members()[static_cast<std::size_t>(m)];
      const double d = (cloud.points.row(i).transpose() - centre).squaredNorm();
      if (d < closest) {
        closest = d;
        representative[static_cast<std::size_t>(v)] = i;
      }
    }
  }
  // Voxel order follows input order, so the shuffle below depends only on input and seed.
  std::mt19937_64 random(options.seed);
  for (std::size_t i = representative.size() - 1; i > 0; --i) {
    // Plain modulo rather than uniform_int_distribution, whose algorithm differs between
    // standard libraries: the same seed gives the same points everywhere.
    std::swap(representative[i], representative[static_cast<std::size_t>(random() % (i + 1))]);
  }
  representative.resize(static_cast<std::size_t>(options.points));
  std::sort(representative.begin(), representative.end());
  result.kept = std::move(representative);
  result.voxel_size = grid.voxel_size();
  result.occupied_voxels = grid.num_voxels();
  result.seconds = start.seconds();
  return result;
}

}  // namespace varen::cleaning

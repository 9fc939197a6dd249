#include "voxel_grid.h"

#include <cmath>

#include "varen/model/error.h"

namespace varen::cleaning::detail {

namespace {
constexpr int kCoordinateBits = 21;
constexpr std::int64_t kCoordinateLimit = std::int64_t{1} << (kCoordinateBits - 1);
}  // namespace

std::uint64_t VoxelGrid::pack(const Eigen::Vector3i& c) {
  const std::uint64_t mask = (std::uint64_t{1} << kCoordinateBits) - 1;
  return ((static_cast<std::uint64_t>(c.x() + kCoordinateLimit) & mask) << (2 * kCoordinateBits)) |
         ((static_cast<std::uint64_t>(c.y() + kCoordinateLimit) & mask) << kCoordinateBits) |
         (static_cast<std::uint64_t>(c.z() + kCoordinateLimit) & mask);
}

VoxelGrid::VoxelGrid(const Eigen::MatrixX3d& points, double voxel_size, const std::vector<int>* subset)
    : voxel_size_(voxel_size) {
  if (!(voxel_size > 0.0)) throw Error("voxel size must be positive, got " + std::to_string(voxel_size));
  const int n = subset ? static_cast<int>(subset->size()) : static_cast<int>(points.rows());
  voxel_of_.resize(n);
  index_.reserve(static_cast<std::size_t>(n / 4 + 16));
  std::vector<Eigen::Vector3d> sums;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = points.row(subset ? (*subset)[i] : i).transpose();
    Eigen::Vector3i c;
    for (int k = 0; k < 3; ++k) {
      const double cell = std::floor(p[k] / voxel_size);
      if (!(std::abs(cell) < static_cast<double>(kCoordinateLimit)))
        throw Error("point at " + std::to_string(p[k]) + " m is out of range for voxels of " +
                    std::to_string(voxel_size) + " m (is the scan in millimetres read as metres?)");
      c[k] = static_cast<int>(cell);
    }
    const auto [it, inserted] = index_.emplace(pack(c), static_cast<int>(counts_.size()));
    if (inserted) {
      counts_.push_back(0);
      coords_.push_back(c);
      sums.emplace_back(Eigen::Vector3d::Zero());
    }
    voxel_of_[i] = it->second;
    ++counts_[it->second];
    sums[it->second] += p;
  }
  const int v = num_voxels();
  centroids_.resize(v, 3);
  offsets_.assign(v + 1, 0);
  for (int j = 0; j < v; ++j) {
    centroids_.row(j) = (sums[j] / counts_[j]).transpose();
    offsets_[j + 1] = offsets_[j] + counts_[j];
  }
  members_.resize(n);
  std::vector<int> cursor(offsets_.begin(), offsets_.end() - 1);
  for (int i = 0; i < n; ++i) members_[cursor[voxel_of_[i]]++] = i;
}

int VoxelGrid::find(const Eigen::Vector3i& c) const {
  for (int k = 0; k < 3; ++k)
    if (std::abs(static_cast<std::int64_t>(c[k])) >= kCoordinateLimit) return -1;
  const auto it = index_.find(pack(c));
  return it == index_.end() ? -1 : it->second;
}

}  // namespace varen::cleaning::detail

#pragma once
// A sparse voxel grid over a point set: which voxel each point falls in, the voxels' point
// counts, centroids and members, and lookup by integer voxel coordinates. Used where the
// cleaning steps need per-voxel bookkeeping that PCL's VoxelGrid filter does not expose
// without a dense leaf layout (which for a 4 m capture volume at 1 cm would be 10^8 cells).

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace varen::cleaning::detail {

class VoxelGrid {
 public:
  // Bins `points` (N x 3, metres) into cubes of edge `voxel_size` (metres). When `subset` is
  // given only those rows are binned and point ids below are positions in `subset`.
  // Throws varen::Error when voxel_size is not positive or a coordinate is too far from the
  // origin for 21-bit voxel coordinates (|x| / voxel_size >= 2^20).
  VoxelGrid(const Eigen::MatrixX3d& points, double voxel_size, const std::vector<int>* subset = nullptr);

  int num_voxels() const { return static_cast<int>(counts_.size()); }
  double voxel_size() const { return voxel_size_; }
  // Voxel of point i (i indexes `subset` when one was given).
  int voxel_of(int i) const { return voxel_of_[i]; }
  const std::vector<int>& voxel_of_points() const { return voxel_of_; }
  int count(int voxel) const { return counts_[voxel]; }
  // Mean of the member points, V x 3.
  const Eigen::MatrixX3d& centroids() const { return centroids_; }
  // Member point ids of `voxel`: members()[member_offsets()[v] .. member_offsets()[v+1]).
  const std::vector<int>& members() const { return members_; }
  const std::vector<int>& member_offsets() const { return offsets_; }
  Eigen::Vector3i coordinates(int voxel) const { return coords_[voxel]; }
  // Voxel at integer coordinates `c`, or -1 when empty.
  int find(const Eigen::Vector3i& c) const;

 private:
  static std::uint64_t pack(const Eigen::Vector3i& c);

  double voxel_size_;
  std::vector<int> voxel_of_;
  std::vector<int> counts_;
  std::vector<Eigen::Vector3i> coords_;
  Eigen::MatrixX3d centroids_;
  std::vector<int> members_;
  std::vector<int> offsets_;
  std::unordered_map<std::uint64_t, int> index_;
};

}  // namespace varen::cleaning::detail

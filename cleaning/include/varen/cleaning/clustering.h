#pragma once
// Euclidean clustering (PCL EuclideanClusterExtraction) of what remains above the floor, and
// the choice of the horse cluster.
//
// For speed the clustering runs on the centroids of a voxel grid of edge `voxel_size`; every
// point then takes the label of its voxel. Two voxels are linked when their centroids are
// closer than `tolerance`, so gaps wider than about `tolerance` split clusters.

#include <Eigen/Core>
#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::cleaning {

struct ClusterOptions {
  // Edge of the downsampling voxels (metres). Coarse is enough: what has to be told apart here
  // (the horse, a handler with no rope, walls, stray points) is decimetres apart.
  double voxel_size = 0.03;
  // Largest gap (metres) between voxel centroids within one cluster. Above the voxel diagonal
  // (5.2 cm at 3 cm voxels) so that sparse grazing-angle surfaces stay in one piece.
  double tolerance = 0.06;
  // The horse is the largest cluster whose bounding-box diagonal lies in this range (metres):
  // a foal's leg is longer than the lower bound, a horse with its handler fits in the upper.
  double min_horse_extent = 0.5;
  double max_horse_extent = 5.0;
};

struct ClusterSummary {
  int points = 0;                                 // Input points in the cluster.
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // Bounding box (metres).
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool horse_like = false;  // Extent within the horse range.
};

struct ClusterResult {
  // Cluster of each input point; clusters are numbered by decreasing size.
  std::vector<int> labels;
  std::vector<ClusterSummary> clusters;
  int horse_cluster = -1;  // Index in `clusters`; -1 when no cluster is horse-like.
  std::vector<int> kept;   // Ascending indices of the horse cluster's points.
  int removed = 0;         // Points in other clusters.
  double seconds = 0.0;
};

// Clusters `cloud` and selects the horse. Never throws on content: no horse-like cluster gives
// horse_cluster == -1 and an empty `kept`.
ClusterResult cluster_points(const model::PointCloud& cloud, const ClusterOptions& options = {});

}  // namespace varen::cleaning

#include <gtest/gtest.h>

#include "support/cleaning_scenes.h"
#include "varen/cleaning/clustering.h"

namespace varen::cleaning {
namespace {

using testing::fraction_kept;
using testing::TaggedScene;

TEST(Clustering, TheHorseIsTheLargestHorseSizedCluster) {
  TaggedScene scene;
  // A huge wall-like sheet (too large for a horse), the horse, a smaller person, and specks.
  scene.rectangle("wall", Eigen::Vector3d(-3, 0, -2.5), Eigen::Vector3d(6, 0, 0), Eigen::Vector3d(0, 3, 0), 0.01);
  scene.capsule("horse", Eigen::Vector3d(-0.6, 1.2, 0), Eigen::Vector3d(0.6, 1.2, 0), 0.3, 0.008);
  scene.capsule("person", Eigen::Vector3d(1.6, 0.2, 0), Eigen::Vector3d(1.6, 1.6, 0), 0.15, 0.008);
  for (int i = 0; i < 20; ++i) {
    scene.points.emplace_back(-1.0 + 0.1 * i, 2.5, 1.0);
    scene.parts.push_back(scene.part("specks"));
  }
  const ClusterResult result = cluster_points(scene.cloud());
  ASSERT_GE(result.horse_cluster, 0);
  EXPECT_FALSE(result.clusters[0].horse_like);  // the wall: 6.7 m diagonal
  EXPECT_EQ(fraction_kept(scene.indices_of("horse"), result.kept), 1.0);
  EXPECT_EQ(fraction_kept(scene.indices_of("person"), result.kept), 0.0);
  EXPECT_EQ(fraction_kept(scene.indices_of("specks"), result.kept), 0.0);
  EXPECT_EQ(result.kept.size(), scene.indices_of("horse").size());
  // Every point carries its cluster, clusters are ordered by size.
  for (std::size_t c = 1; c < result.clusters.size(); ++c)
    EXPECT_GE(result.clusters[c - 1].points, result.clusters[c].points);
  EXPECT_EQ(result.clusters.size(), 3u + 20u);
}

TEST(Clustering, NothingHorseSized) {
  TaggedScene scene;
  scene.capsule("ball", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0, 0), 0.1, 0.01);
  const ClusterResult result = cluster_points(scene.cloud());
  EXPECT_EQ(result.horse_cluster, -1);
  EXPECT_TRUE(result.kept.empty());
}

}  // namespace
}  // namespace varen::cleaning

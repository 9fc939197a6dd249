#include <gtest/gtest.h>

#include <random>

#include "support/cleaning_scenes.h"
#include "varen/cleaning/normal_estimation.h"
#include "varen/cleaning/outlier_removal.h"
#include "varen/cleaning/point_selection.h"
#include "varen/cleaning/resampling.h"
#include "varen/model/error.h"

namespace varen::cleaning {
namespace {

using testing::fraction_kept;
using testing::TaggedScene;

TEST(OutlierRemoval, RemovesScatteredPointsNearASurface) {
  TaggedScene scene;
  scene.capsule("surface", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), 0.3, 0.006, 0.0015);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> offset(0.05, 0.15);
  std::normal_distribution<double> gauss(0, 1);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d d(0, gauss(random), gauss(random));
    d.normalize();
    scene.points.emplace_back(Eigen::Vector3d(0.5, 0, 0) + (0.3 + offset(random)) * d);
    scene.parts.push_back(scene.part("outliers"));
  }
  // 200 outliers on 8k voxels are 2.5%, eight times a scanner's rate: they widen the spread the
  // threshold is measured in, so the default 5 deviations let 13% stay. 3 is the classic value.
  OutlierOptions options;
  options.stddev_multiplier = 3.0;
  const OutlierResult result = remove_statistical_outliers(scene.cloud(), options);
  EXPECT_GE(fraction_kept(scene.indices_of("surface"), result.kept), 0.995);
  EXPECT_LE(fraction_kept(scene.indices_of("outliers"), result.kept), 0.05);
}

TEST(Resampling, ExactCountEvenlySpreadAndDeterministic) {
  TaggedScene scene;
  // Density 4x higher on one half of a flat square: the resampled density must be even.
  scene.rectangle("sparse", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), 0.006);
  scene.rectangle("dense", Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), 0.003);
  const model::PointCloud cloud = scene.cloud();
  ResampleOptions options;
  options.points = 5000;
  const ResampleResult a = resample_evenly(cloud, options);
  ASSERT_EQ(a.kept.size(), 5000u);
  const auto sparse = scene.indices_of("sparse");
  const double share = fraction_kept(sparse, a.kept) * static_cast<double>(sparse.size()) / 5000.0;
  // Equal areas: half of the points on each half, within the voxel quantisation (a few %).
  EXPECT_NEAR(share, 0.5, 0.03);
  EXPECT_EQ(resample_evenly(cloud, options).kept, a.kept);
  options.seed = 1;
  EXPECT_NE(resample_evenly(cloud, options).kept, a.kept);
  options.points = static_cast<int>(cloud.size()) + 1;
  EXPECT_THROW(resample_evenly(cloud, options), Error);
  // A batch run keeps every point of a cloud short of the count instead.
  options.allow_fewer = true;
  const ResampleResult all = resample_evenly(cloud, options);
  ASSERT_EQ(all.kept.size(), cloud.size());
  for (size_t i = 0; i < all.kept.size(); ++i) EXPECT_EQ(all.kept[i], static_cast<int>(i));
}

TEST(NormalEstimation, CapsuleNormalsPointOutwards) {
  TaggedScene scene;
  const double radius = 0.3;
  scene.capsule("surface", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), radius, 0.006, 0.0005);
  const model::PointCloud surface = scene.cloud();
  std::vector<int> every_tenth;
  for (int i = 0; i < static_cast<int>(surface.size()); i += 10) every_tenth.push_back(i);
  const model::PointCloud points = select_points(surface, every_tenth);
  const Eigen::MatrixX3d normals = estimate_normals(points, surface);
  int aligned = 0, outward = 0;
  for (Eigen::Index i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points.points.row(i).transpose();
    const Eigen::Vector3d axis_point(std::clamp(p.x(), 0.0, 1.0), 0, 0);
    const Eigen::Vector3d truth = (p - axis_point).normalized();
    EXPECT_NEAR(normals.row(i).norm(), 1.0, 1e-9);
    // 12 neighbours of a 6 mm random sampling span ~1 cm: 0.5 mm noise tilts the plane fit by
    // ~3 degrees (one sigma); 10 degrees is beyond three.
    if (normals.row(i).dot(truth.transpose()) > std::cos(10.0 * M_PI / 180)) ++aligned;
    if (normals.row(i).dot(truth.transpose()) > 0) ++outward;
  }
  EXPECT_GE(aligned, 0.99 * static_cast<double>(points.size()));
  EXPECT_EQ(outward, points.size());
}

}  // namespace
}  // namespace varen::cleaning

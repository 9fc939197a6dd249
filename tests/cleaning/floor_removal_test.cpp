#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "support/cleaning_scenes.h"
#include "varen/cleaning/floor_removal.h"

namespace varen::cleaning {
namespace {

using testing::fraction_kept;
using testing::TaggedScene;

constexpr double kFloorNoise = 0.001;  // metres, as the capture simulator's floor

// A 3 m x 3 m floor tilted by 2 degrees with 1 mm noise, and a 20 x 30 x 20 cm box standing on it
// (the box's walls reach down into the floor's noise band, like a hoof).
struct BoxOnFloor {
  TaggedScene scene;
  Eigen::Vector3d true_up;
  BoxOnFloor() {
    scene.rectangle("floor", Eigen::Vector3d(-1.5, 0, -1.5), Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(3, 0, 0), 0.008,
                    kFloorNoise);
    scene.open_box("box", Eigen::Vector3d(0.2, 0, -0.1), Eigen::Vector3d(0.2, 0.3, 0.2), 0.004, 0.0005);
    const Eigen::Matrix3d tilt =
        Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d(1, 0, 1).normalized()).toRotationMatrix();
    scene.transform(tilt, Eigen::Vector3d(0.3, 0.7, -0.2));
    true_up = tilt * Eigen::Vector3d::UnitY();
  }
};

TEST(FloorRemoval, FindsTiltedPlaneAndItsNoise) {
  BoxOnFloor s;
  const FloorResult result = remove_floor(s.scene.cloud());
  ASSERT_TRUE(result.found) << result.reason;
  // Least squares over ~140k points with 1 mm noise on 3 m: the normal is good to ~1e-5 rad.
  EXPECT_GT(result.plane.normal.dot(s.true_up), std::cos(0.05 * M_PI / 180));
  EXPECT_NEAR(result.plane.height(Eigen::Vector3d(0.3, 0.7, -0.2)), 0.0, 5e-4);
  EXPECT_NEAR(result.noise_sigma, kFloorNoise, 0.1 * kFloorNoise);
  EXPECT_NEAR(result.band_height, 4 * result.noise_sigma, 1e-12);
}

TEST(FloorRemoval, RemovesFloorBandButKeepsTheBoxFoot) {
  BoxOnFloor s;
  const FloorResult result = remove_floor(s.scene.cloud());
  ASSERT_TRUE(result.found);
  const auto floor = s.scene.indices_of("floor");
  const auto box = s.scene.indices_of("box");
  EXPECT_LE(fraction_kept(floor, result.kept), 0.005);
  // Every box point is kept, including the wall points inside the noise band.
  EXPECT_EQ(fraction_kept(box, result.kept), 1.0);
  EXPECT_GT(result.feet_kept, 0);
}

TEST(FloorRemoval, GivenUpFindsTheSamePlane) {
  BoxOnFloor s;
  FloorOptions options;
  // The given axis restricts the search; the side holding the scene decides the sign.
  options.up = -Eigen::Vector3d::UnitY();
  const FloorResult result = remove_floor(s.scene.cloud(), options);
  ASSERT_TRUE(result.found) << result.reason;
  EXPECT_GT(result.plane.normal.dot(s.true_up), std::cos(0.05 * M_PI / 180));
  EXPECT_LE(fraction_kept(s.scene.indices_of("floor"), result.kept), 0.005);
}

TEST(FloorRemoval, ALoneBlobHasNoFloor) {
  // The plane tangent to a convex blob has everything on one side, but it holds a narrow strip.
  TaggedScene scene;
  scene.capsule("blob", Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 1, 0), 0.3, 0.01);
  const FloorResult result = remove_floor(scene.cloud());
  EXPECT_FALSE(result.found) << "plane normal " << result.plane.normal.transpose();
  EXPECT_FALSE(result.reason.empty());
  EXPECT_EQ(result.kept.size(), scene.points.size());
}

TEST(FloorRemoval, AnAllFloorScanKeepsOnlyItsNoiseTail) {
  TaggedScene scene;
  scene.rectangle("floor", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(2, 0, 0), 0.01,
                  kFloorNoise);
  const FloorResult result = remove_floor(scene.cloud());
  ASSERT_TRUE(result.found) << result.reason;
  // Only the Gaussian tail beyond 4 sigma (3e-5 of the points) stays.
  EXPECT_LE(result.kept.size(), 4e-4 * scene.points.size());
}

TEST(FloorRemoval, IsolatedNoiseAboveTheBandDoesNotRescueFloor) {
  TaggedScene scene;
  scene.rectangle("floor", Eigen::Vector3d(-1, 0, -1), Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(2, 0, 0), 0.008,
                  kFloorNoise);
  // Lone points 1 cm above the floor: fewer than foot_min_support within the foot radius.
  for (int i = 0; i < 50; ++i) {
    scene.points.emplace_back(-0.9 + 0.036 * i, 0.01, 0.3);
    scene.parts.push_back(scene.part("specks"));
  }
  const FloorResult result = remove_floor(scene.cloud());
  ASSERT_TRUE(result.found);
  EXPECT_EQ(result.feet_kept, 0);
}

}  // namespace
}  // namespace varen::cleaning

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>

#include "support/cleaning_scenes.h"
#include "varen/cleaning/clean_scan.h"
#include "varen/model/error.h"

namespace varen::cleaning {
namespace {

using testing::TaggedScene;

// A floor with a horse-like capsule on four legs, a handler joined by a rope, and outliers.
TaggedScene stable_scene() {
  TaggedScene scene;
  scene.rectangle("floor", Eigen::Vector3d(-2, 0, -1.5), Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(4, 0, 0), 0.012,
                  0.001);
  scene.capsule("horse", Eigen::Vector3d(-0.6, 1.2, 0), Eigen::Vector3d(0.6, 1.2, 0), 0.3, 0.006, 0.0015);
  for (double x : {-0.5, 0.5})
    for (double z : {-0.15, 0.15})
      scene.cylinder("horse", Eigen::Vector3d(x, 0.0, z), Eigen::Vector3d(x, 0.95, z), 0.035, 0.006, 0.0015);
  scene.capsule("handler", Eigen::Vector3d(1.85, 0.16, 0.3), Eigen::Vector3d(1.85, 1.6, 0.3), 0.15, 0.006, 0.0015);
  scene.cylinder("rope", Eigen::Vector3d(0.905, 1.15, 0.05), Eigen::Vector3d(1.72, 1.1, 0.27), 0.01, 0.004, 0.0005);
  return scene;
}

std::string message_of(const model::PointCloud& cloud, CleanOptions options = {}) {
  options.source = "frame.ply";
  try {
    clean_scan(cloud, options);
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

TEST(CleanScan, ChainsTheStepsAndTracksEveryPoint) {
  TaggedScene scene = stable_scene();
  CleanOptions options;
  options.resample.points = 5000;
  const CleanResult result = clean_scan(scene.cloud(), options);
  ASSERT_EQ(result.cloud.size(), 5000);
  ASSERT_TRUE(result.cloud.has_normals());
  EXPECT_TRUE(result.normals_estimated);
  EXPECT_TRUE(result.warnings.empty());
  EXPECT_TRUE(result.floor.found);
  ASSERT_EQ(result.fate.size(), scene.points.size());
  auto share = [&](const char* part, PointFate fate) {
    const auto ids = scene.indices_of(part);
    double hits = 0;
    for (int i : ids) hits += result.fate[static_cast<std::size_t>(i)] == fate;
    return hits / static_cast<double>(ids.size());
  };
  EXPECT_GE(share("floor", PointFate::Floor), 0.995);
  EXPECT_GE(share("horse", PointFate::Kept), 0.99);
  EXPECT_LE(share("handler", PointFate::Kept), 0.005);
  EXPECT_LE(share("rope", PointFate::Kept), 0.005);
  for (int i : result.source_indices) EXPECT_EQ(result.fate[static_cast<std::size_t>(i)], PointFate::Kept);
}

TEST(CleanScan, EmptyScanIsAnError) {
  EXPECT_NE(message_of(model::PointCloud{}).find("frame.ply: the scan has no points"), std::string::npos);
}

TEST(CleanScan, NonFiniteCoordinatesAreAnError) {
  model::PointCloud cloud = stable_scene().cloud();
  cloud.points(10, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message_of(cloud).find("point 10 has a NaN or infinite coordinate"), std::string::npos);
  cloud.points(10, 1) = std::numeric_limits<double>::infinity();
  EXPECT_NE(message_of(cloud).find("point 10"), std::string::npos);
}

TEST(CleanScan, AnImplausibleExtentBlamesTheUnitsOnlyWhenOtherUnitsCouldFixIt) {
  model::PointCloud cloud = stable_scene().cloud();
  CleanOptions metres, millimetres;
  metres.units = model::Units::Metres;
  millimetres.units = model::Units::Millimetres;
  cloud.points *= 1000.0;
  EXPECT_NE(message_of(cloud, metres)
                .find("more than the 20 m a capture volume can hold: is it in millimetres read as "
                      "metres?"),
            std::string::npos);
  EXPECT_EQ(message_of(cloud).find("read as"), std::string::npos) << message_of(cloud);
  cloud.points *= 1e-6;
  EXPECT_NE(message_of(cloud, millimetres).find("metres read as millimetres"), std::string::npos);
  EXPECT_NE(message_of(cloud).find("the scan is degenerate: all its points lie within"), std::string::npos)
      << message_of(cloud);
  EXPECT_EQ(message_of(cloud, metres).find("read as"), std::string::npos) << message_of(cloud, metres);
}

TEST(CleanScan, AllFloorScanIsAnError) {
  TaggedScene scene;
  scene.rectangle("floor", Eigen::Vector3d(-2, 0, -1.5), Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(4, 0, 0), 0.01,
                  0.001);
  EXPECT_NE(message_of(scene.cloud()).find("an all-floor scan?"), std::string::npos);
}

TEST(CleanScan, NoFloorIsAWarningNotAnError) {
  TaggedScene scene;
  scene.capsule("horse", Eigen::Vector3d(-0.6, 1.2, 0), Eigen::Vector3d(0.6, 1.2, 0), 0.3, 0.006, 0.0015);
  CleanOptions options;
  options.resample.points = 2000;
  const CleanResult result = clean_scan(scene.cloud(), options);
  EXPECT_FALSE(result.floor.found);
  ASSERT_EQ(result.warnings.size(), 1u);
  EXPECT_EQ(result.warnings[0].first, "no_floor");
  EXPECT_EQ(result.cloud.size(), 2000);
}

TEST(CleanScan, TooFewPointsForTheRequestedCountIsAnError) {
  TaggedScene scene;
  scene.capsule("horse", Eigen::Vector3d(-0.6, 1.2, 0), Eigen::Vector3d(0.6, 1.2, 0), 0.3, 0.03);
  CleanOptions options;
  options.resample.points = 20000;
  EXPECT_NE(message_of(scene.cloud(), options).find("fewer than the 20000 requested"), std::string::npos);
}

}  // namespace
}  // namespace varen::cleaning

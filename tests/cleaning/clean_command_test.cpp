#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cleaning_scenes.h"
#include "support/cli_run.h"
#include "varen/cleaning/clean_scan.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"

namespace varen {
namespace {

namespace fs = std::filesystem;

struct CleanCli : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("varen_clean_cli_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  // Runs `varen clean ARGS`; returns the exit code, stderr in `error`.
  int run(const std::string& args, std::string* error = nullptr) {
    return testing::run_varen("clean " + args, dir, error);
  }
};

model::PointCloud horse_scene() {
  testing::TaggedScene scene;
  scene.rectangle("floor", Eigen::Vector3d(-2, 0, -1.5), Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(4, 0, 0), 0.015,
                  0.001);
  scene.capsule("horse", Eigen::Vector3d(-0.6, 1.2, 0), Eigen::Vector3d(0.6, 1.2, 0), 0.3, 0.008, 0.0015);
  for (double x : {-0.5, 0.5})
    for (double z : {-0.15, 0.15})
      scene.cylinder("horse", Eigen::Vector3d(x, 0.0, z), Eigen::Vector3d(x, 0.95, z), 0.035, 0.008, 0.0015);
  return scene.cloud();
}

TEST_F(CleanCli, WritesTheCleanedScanAndAReport) {
  model::PointCloud raw = horse_scene();
  raw.points *= 1000.0;  // a scanner export in millimetres, read with --units auto
  cleaning::write_point_cloud_ply((dir / "frame.ply").string(), raw);
  const std::string out = (dir / "clean.ply").string(), report = (dir / "report.json").string();
  std::string error;
  ASSERT_EQ(run((dir / "frame.ply").string() + " --out " + out + " --points 3000 --report " + report + " --threads 2",
                &error),
            0)
      << error;
  const model::PointCloud cleaned = cleaning::read_point_cloud(out, model::Units::Metres);
  EXPECT_EQ(cleaned.size(), 3000);
  EXPECT_TRUE(cleaned.has_normals());
  // Nothing of the floor is left but the feet: a point near floor level lies at a leg, within
  // the feet rescue radius (1.2 cm) of its 3.5 cm wall.
  for (Eigen::Index i = 0; i < cleaned.size(); ++i) {
    if (cleaned.points(i, 1) > 0.01) continue;
    double nearest_leg = 1e9;
    for (double x : {-0.5, 0.5})
      for (double z : {-0.15, 0.15})
        nearest_leg = std::min(nearest_leg, std::hypot(cleaned.points(i, 0) - x, cleaned.points(i, 2) - z));
    EXPECT_LT(nearest_leg, 0.035 + 0.012 + 0.004) << "point " << i << " at " << cleaned.points.row(i);
  }
  const nlohmann::json json = nlohmann::json::parse(read_file(report));
  ASSERT_EQ(json["frames"].size(), 1u);
  EXPECT_TRUE(json["frames"][0]["floor"]["found"].get<bool>());
  EXPECT_GT(json["frames"][0]["removed"]["floor"].get<int>(), 0);
}

TEST_F(CleanCli, BadInputsFailWithOneLineAndNoOutput) {
  const std::string out = (dir / "clean.ply").string();
  std::string error;
  cleaning::write_point_cloud_ply((dir / "empty.ply").string(), model::PointCloud{});
  EXPECT_EQ(run((dir / "empty.ply").string() + " --out " + out, &error), 1);
  EXPECT_NE(error.find("empty.ply: the scan has no points"), std::string::npos) << error;

  model::PointCloud raw = horse_scene();
  raw.points *= 1000.0;
  cleaning::write_point_cloud_ply((dir / "mm.ply").string(), raw);
  EXPECT_EQ(run((dir / "mm.ply").string() + " --units m --out " + out, &error), 1);
  EXPECT_NE(error.find("millimetres read as metres"), std::string::npos) << error;

  EXPECT_EQ(run((dir / "mm.ply").string() + " --up 0,0 --out " + out, &error), 2);  // A usage error.
  EXPECT_NE(error.find("--up: expected three numbers"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(out));
}

// The cleaning library words a units mistake in terms of the scan; the CLI names its flag.
TEST_F(CleanCli, UnitsMistakeNamesTheFlagOnlyInTheCli) {
  model::PointCloud raw = horse_scene();
  raw.points *= 1000.0;
  cleaning::CleanOptions options;
  options.source = "mm.ply";
  options.units = model::Units::Metres;
  try {
    cleaning::clean_scan(raw, options);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_EQ(std::string(error.what()).find("--"), std::string::npos) << error.what();
  }
  cleaning::write_point_cloud_ply((dir / "mm.ply").string(), raw);
  std::string error;
  EXPECT_EQ(run((dir / "mm.ply").string() + " --units m --out " + (dir / "out.ply").string(), &error), 1);
  EXPECT_NE(error.find("is it in millimetres read as metres? (try --units mm or auto)"), std::string::npos) << error;
}

// With several inputs a bad one is reported and the rest are cleaned; --strict stops at it.
TEST_F(CleanCli, EveryBadInputIsReportedAndTheOthersAreCleaned) {
  model::PointCloud raw = horse_scene();
  cleaning::write_point_cloud_ply((dir / "good.ply").string(), raw);
  cleaning::write_point_cloud_ply((dir / "empty.ply").string(), model::PointCloud{});
  model::PointCloud same;
  same.points = Eigen::MatrixX3d::Constant(100, 3, 0.5);
  cleaning::write_point_cloud_ply((dir / "same.ply").string(), same);
  const std::string inputs =
      (dir / "empty.ply").string() + " " + (dir / "good.ply").string() + " " + (dir / "same.ply").string();
  std::string error;
  EXPECT_EQ(run(inputs + " --out " + (dir / "out").string() + " --points 3000 --threads 2", &error), 1);
  EXPECT_EQ(error, "error: " + (dir / "empty.ply").string() +
                       ": the scan has no points\nerror: " + (dir / "same.ply").string() +
                       ": the scan is degenerate: all its points lie within 0 m, less than the 0.3 m a horse "
                       "needs\nerror: 2 of 3 scans could not be cleaned (errors above)\n");
  EXPECT_EQ(cleaning::read_point_cloud((dir / "out" / "good.ply").string(), model::Units::Metres).size(), 3000);
  EXPECT_FALSE(fs::exists(dir / "out" / "empty.ply"));

  EXPECT_EQ(run(inputs + " --out " + (dir / "strict").string() + " --points 3000 --strict", &error), 1);
  EXPECT_EQ(error, "error: " + (dir / "empty.ply").string() + ": the scan has no points\n");
  EXPECT_FALSE(fs::exists(dir / "strict" / "good.ply"));
}

// A scan whose points all lie in one spot is degenerate in any units: no --units hint.
TEST_F(CleanCli, AllPointsIdenticalIsADegenerateScanNotAUnitsMistake) {
  model::PointCloud same;
  same.points = Eigen::MatrixX3d::Constant(100, 3, 0.5);
  cleaning::write_point_cloud_ply((dir / "same.ply").string(), same);
  for (const char* units : {"auto", "m", "mm"}) {
    SCOPED_TRACE(units);
    std::string error;
    EXPECT_EQ(run((dir / "same.ply").string() + " --units " + units + " --out " + (dir / "o.ply").string(), &error), 1);
    EXPECT_EQ(error,
              "error: " + (dir / "same.ply").string() +
                  ": the scan is degenerate: all its points lie within 0 m, less than the 0.3 m a horse needs\n");
  }
  // A horse in metres read as millimetres is a units mistake, and the hint fits the units given.
  cleaning::write_point_cloud_ply((dir / "m.ply").string(), horse_scene());
  std::string error;
  EXPECT_EQ(run((dir / "m.ply").string() + " --units mm --out " + (dir / "o.ply").string(), &error), 1);
  EXPECT_NE(error.find("is it in metres read as millimetres? (try --units m or auto)\n"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir / "o.ply"));
}

}  // namespace
}  // namespace varen

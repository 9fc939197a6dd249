// `varen annotate` on the command line, for the cases that end before the server starts: the
// usage errors (exit 2), bad inputs (exit 1, one line naming the file) and a run with nothing to annotate.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cli_run.h"

namespace {

namespace fs = std::filesystem;

class AnnotateCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("varen-annotate-cli-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
};

TEST_F(AnnotateCommandTest, ScanAndFramesTogetherOrNeitherIsAUsageError) {
  std::string error;
  EXPECT_EQ(varen::testing::run_varen("annotate", root_, &error), 2);
  EXPECT_NE(error.find("give either SCAN or --frames"), std::string::npos) << error;
  EXPECT_EQ(varen::testing::run_varen("annotate a.ply --frames run/h/sequences/walk", root_, &error), 2);
  EXPECT_EQ(varen::testing::run_varen("annotate --frames run/h/sequences/walk --landmarks l.json", root_, &error), 2);
  EXPECT_NE(error.find("--landmarks is for one SCAN"), std::string::npos) << error;
  EXPECT_EQ(varen::testing::run_varen("annotate a.ply --port 70000", root_, &error), 2);
}

TEST_F(AnnotateCommandTest, MissingScanOrRunFolderIsOneErrorNamingIt) {
  std::string error;
  const std::string missing = (root_ / "missing.ply").string();
  EXPECT_EQ(varen::testing::run_varen("annotate " + missing, root_, &error), 1);
  EXPECT_EQ(error, "error: " + missing + ": no such file\n");
  EXPECT_EQ(varen::testing::run_varen("annotate --frames " + root_.string(), root_, &error), 1);
  EXPECT_NE(error.find(root_.string() + ": not a sequence folder"), std::string::npos) << error;
}

TEST_F(AnnotateCommandTest, ARunWithoutFlaggedFramesHasNothingToServe) {
  const fs::path frame = root_ / "run/horse/sequences/walk/frame_000000";
  fs::create_directories(frame);
  std::ofstream(frame / "metrics.json") << nlohmann::json{{"status", "ok"},
                                                          {"flags", nlohmann::json::array()},
                                                          {"fit", {{"scan_to_mesh_mm", {{"median", 1.0}}}}}}
                                               .dump();
  std::string error;
  EXPECT_EQ(
      varen::testing::run_varen("annotate --frames " + (root_ / "run/horse/sequences/walk").string(), root_, &error), 0)
      << error;
  EXPECT_NE(varen::read_file((root_ / "stdout.txt").string()).find("none of 1 frames is failed, flagged or slipped"),
            std::string::npos);
}

}  // namespace

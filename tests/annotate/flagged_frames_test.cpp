// Which frames of a `varen register` sequence `varen annotate --frames` offers, where their
// landmarks go, and the command it prints to re-run them.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/tools/annotate/flagged_frames.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class FlaggedFramesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("varen-flagged-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "data/horse/sequences/walk");
    fs::create_directories(root_ / "run");
    std::ofstream(root_ / "run/summary.json")
        << json{{"command_line", {"varen", "register", "../data", "--out", "my run"}}}.dump();
  }
  void TearDown() override { fs::remove_all(root_); }

  // A raw frame in the dataset and its folder in the run, with metrics.json as `varen register` writes it.
  void write_frame(const std::string& frame, const std::string& status, const json& flags, double median_mm) {
    std::ofstream(root_ / "data/horse/sequences/walk" / (frame + ".ply")) << "ply\n";
    const fs::path dir = root_ / "run/horse/sequences/walk" / frame;
    fs::create_directories(dir);
    std::ofstream(dir / "model.ply") << "ply\n";
    json metrics = {
        {"status", status},
        {"reason", status == "ok" ? "" : "the fit diverged"},
        {"flags", flags},
        {"inputs", {{"dataset_path", {{"root", "../data"}, {"scan", "horse/sequences/walk/" + frame + ".ply"}}}}}};
    if (status == "ok") metrics["fit"] = {{"scan_to_mesh_mm", {{"median", median_mm}}}};
    std::ofstream(dir / "metrics.json") << metrics.dump();
  }

  fs::path root_;
};

TEST_F(FlaggedFramesTest, FailedFlaggedAndSlippedFramesAreOfferedInFrameOrder) {
  write_frame("frame_000003", "ok", json::array(), 9.5);  // slipped
  write_frame("frame_000000", "ok", json::array(), 1.2);  // fine
  write_frame("frame_000002", "failed", json::array(), 0.0);
  write_frame("frame_000001", "ok", {{{"name", "missing_part"}, {"reason", "no head"}}}, 1.5);
  const varen::tools::FlaggedFrames flagged =
      varen::tools::read_flagged_frames((root_ / "run/horse/sequences/walk").string(), 6.0);
  EXPECT_EQ(flagged.frames, 4);
  ASSERT_EQ(flagged.items.size(), 3u);
  EXPECT_EQ(flagged.items[0].frame_stem, "frame_000001");
  EXPECT_EQ(flagged.items[0].note, "missing_part: no head");
  EXPECT_EQ(flagged.items[1].note, "failed: the fit diverged");
  EXPECT_NE(flagged.items[2].note.find("slipped: scan-to-mesh median 9.5 mm"), std::string::npos);
  for (const varen::tools::AnnotationItem& item : flagged.items) {
    EXPECT_TRUE(fs::equivalent(item.scan_path, root_ / "data/horse/sequences/walk" / (item.frame_stem + ".ply")));
    EXPECT_EQ(fs::path(item.landmarks_path).lexically_normal(),
              (root_ / "data/horse/sequences/walk/landmarks.json").lexically_normal());
    EXPECT_TRUE(fs::equivalent(item.mesh_path, root_ / "run/horse/sequences/walk" / item.frame_stem / "model.ply"));
  }
  EXPECT_EQ(flagged.resume_command, "varen register ../data --out 'my run' --resume");
}

TEST_F(FlaggedFramesTest, NoFlaggedFrameGivesNoItem) {
  write_frame("frame_000000", "ok", json::array(), 1.0);
  const varen::tools::FlaggedFrames flagged =
      varen::tools::read_flagged_frames((root_ / "run/horse/sequences/walk/").string(), 6.0);
  EXPECT_EQ(flagged.frames, 1);
  EXPECT_TRUE(flagged.items.empty());
}

TEST_F(FlaggedFramesTest, WrongFolderOrMissingRawScanIsOneErrorNamingIt) {
  EXPECT_THROW(varen::tools::read_flagged_frames((root_ / "run").string(), 6.0), varen::Error);
  EXPECT_THROW(varen::tools::read_flagged_frames((root_ / "run/horse/sequences/trot").string(), 6.0), varen::Error);
  write_frame("frame_000000", "failed", json::array(), 0.0);
  fs::remove(root_ / "data/horse/sequences/walk/frame_000000.ply");
  try {
    varen::tools::read_flagged_frames((root_ / "run/horse/sequences/walk").string(), 6.0);
    ADD_FAILURE() << "a flagged frame without its raw scan was offered";
  } catch (const varen::Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("metrics.json: key 'inputs.dataset_path.scan'"), std::string::npos) << message;
  }
}

}  // namespace

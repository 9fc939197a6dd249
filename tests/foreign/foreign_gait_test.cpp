// The foreign gaits: the stated limb range is reached, fast gaits are fast, bad files are one-line errors.

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>

#include "varen/model/error.h"
#include "varen/tools/foreign/gait.h"

namespace varen::tools {
namespace {

const ForeignSkeleton& skeleton() {
  static const ForeignSkeleton s = build_foreign_skeleton(ForeignAnatomy{});
  return s;
}

struct LimbRange {
  double low = 1e9, high = -1e9;
};

LimbRange limb_range(const ForeignGait& gait, const std::string& top, const std::string& hoof) {
  LimbRange range;
  for (int i = 0; i < 400; ++i) {
    const double angle = limb_swing_angle(skeleton(), foreign_gait_pose(gait, skeleton(), i / 400.0), top, hoof);
    range.low = std::min(range.low, angle);
    range.high = std::max(range.high, angle);
  }
  return range;
}

TEST(ForeignGait, EveryLegSwingsThroughTheStatedRange) {
  const ForeignGaitLibrary gaits = read_foreign_gaits(default_foreign_gaits_path());
  for (const char* name : {"stand", "walk", "trot", "canter", "gallop"}) ASSERT_EQ(gaits.count(name), 1u) << name;
  for (const auto& [name, gait] : gaits) {
    for (const auto& [top, hoof] :
         std::vector<std::pair<std::string, std::string>>{{"fore_left_shoulder", "fore_left_hoof"},
                                                          {"fore_right_shoulder", "fore_right_hoof"},
                                                          {"hind_left_thigh", "hind_left_hoof"},
                                                          {"hind_right_thigh", "hind_right_hoof"}}) {
      const LimbRange range = limb_range(gait, top, hoof);
      EXPECT_GE(range.high, gait.limb_swing_deg) << name << " " << top;
      EXPECT_LE(range.low, -gait.limb_swing_deg) << name << " " << top;
      // Stated, not exceeded by much: a leg past 90 degrees would be a broken curve.
      EXPECT_LT(range.high - range.low, 2.0 * gait.limb_swing_deg + 40.0) << name << " " << top;
    }
  }
  EXPECT_GE(gaits.at("gallop").limb_swing_deg, 60.0);
  EXPECT_GE(gaits.at("canter").limb_swing_deg, 45.0);
  EXPECT_LE(gaits.at("walk").limb_swing_deg, 30.0);
}

TEST(ForeignGait, FastGaitsRaiseTheTailAndSwingTheNeck) {
  const ForeignGaitLibrary gaits = read_foreign_gaits(default_foreign_gaits_path());
  const int tail = skeleton().index("tail_root"), neck = skeleton().index("neck_root");
  for (const char* name : {"trot", "canter", "gallop"}) {
    double neck_low = 1e9, neck_high = -1e9, tail_mean = 0.0;
    for (int i = 0; i < 100; ++i) {
      const Eigen::MatrixX3d pose = foreign_gait_pose(gaits.at(name), skeleton(), i / 100.0);
      neck_low = std::min(neck_low, pose(neck, 2));
      neck_high = std::max(neck_high, pose(neck, 2));
      tail_mean += pose(tail, 2) / 100.0;
    }
    EXPECT_LT(tail_mean, -20.0 * 3.14159265 / 180.0) << name;  // Negative z lifts the tail up and back.
    EXPECT_GT(neck_high - neck_low, 10.0 * 3.14159265 / 180.0) << name;
  }
}

TEST(ForeignGait, BadFilesAndUnknownBonesAreOneLineErrors) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("varen-gaits-" + std::to_string(::getpid()) + ".json")).string();
  auto expect_error = [&](const std::string& text, const std::string& expected) {
    std::ofstream(path) << text;
    try {
      const ForeignGaitLibrary gaits = read_foreign_gaits(path);
      foreign_gait_pose(gaits.begin()->second, skeleton(), 0.0);
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(expected), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  };
  expect_error(R"({"gaits": {"g": {"channels": [{"bone": "neck_root", "axis": "w"}]}}})", "gaits.g.channels[0].axis");
  expect_error(R"({"gaits": {"g": {"leg_offsets": {"fore_middle": 0.1}}}})", "gaits.g.leg_offsets.fore_middle");
  expect_error(R"({"gaits": {"g": {"channels": [{"bone": "LFLeg1", "axis": "z"}]}}})", "no bone 'LFLeg1'");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace varen::tools

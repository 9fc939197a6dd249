// Frame quality on the capsule horse (VAREN's part names): coverage of every part, and the
// "missing_part" flag for a scan without its head or without a leg, but not without its ears.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/capsule_horse_model.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/registration/frame_quality.h"
#include "varen/tools/simulator/capture_layout.h"
#include "varen/tools/simulator/part_vertices.h"

namespace varen::registration {
namespace {

class FrameQualityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    horse_ = new model::BodyModel(testing::make_capsule_horse_model(8));
    posed_ = new Eigen::MatrixX3d(model::evaluate(*horse_, model::Params::zero(*horse_)).vertices);
  }
  static void TearDownTestSuite() {
    delete horse_;
    delete posed_;
  }

  // A dense scan of the posed horse without the faces touching the parts `removed` (and their descendants).
  static model::PointCloud scan_without(const std::vector<std::string>& removed) {
    model::TriangleMesh mesh;
    mesh.vertices = *posed_;
    mesh.faces = horse_->faces;
    if (!removed.empty()) {
      std::vector<char> drop(static_cast<size_t>(mesh.faces.rows()), 0);
      for (int f : tools::faces_touching(mesh.faces, tools::part_vertices(*horse_, removed)))
        drop[static_cast<size_t>(f)] = 1;
      Eigen::MatrixX3i kept(mesh.faces.rows(), 3);
      Eigen::Index count = 0;
      for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
        if (!drop[static_cast<size_t>(f)]) kept.row(count++) = mesh.faces.row(f);
      mesh.faces = kept.topRows(count);
    }
    return cleaning::sample_mesh_surface(mesh, 150000, 4);
  }

  static FrameQuality assess(const model::PointCloud& scan) {
    return assess_frame_quality(*horse_, *posed_, scan, read_quality_config(shipped_quality_config_path(), *horse_));
  }

  static model::BodyModel* horse_;
  static Eigen::MatrixX3d* posed_;
};

model::BodyModel* FrameQualityTest::horse_ = nullptr;
Eigen::MatrixX3d* FrameQualityTest::posed_ = nullptr;

TEST_F(FrameQualityTest, FullScanCoversEveryPartAndRaisesNoFlag) {
  const FrameQuality quality = assess(scan_without({}));
  EXPECT_TRUE(quality.flags.empty());
  EXPECT_FALSE(quality.missing_part());
  // 150k random samples put a point within 1 cm of nearly every vertex; the few misses are capsule tips.
  for (const auto& [name, coverage] : quality.part_coverage) EXPECT_GT(coverage, 0.85) << name;
  EXPECT_EQ(quality.group_coverage.size(), 5u);
}

TEST_F(FrameQualityTest, RemovedHeadIsFlagged) {
  const FrameQuality quality = assess(scan_without({"Head"}));
  ASSERT_EQ(quality.flags.size(), 1u);
  EXPECT_EQ(quality.flags[0].code, "missing_part");
  EXPECT_EQ(quality.flags[0].group, "head");
  EXPECT_NE(quality.flags[0].reason.find("Head"), std::string::npos) << quality.flags[0].reason;
  EXPECT_LT(quality.group_coverage.at("head"), 0.25);
  EXPECT_GT(quality.group_coverage.at("left_front_leg"), 0.85);
  EXPECT_TRUE(quality.missing_part());
  const nlohmann::json json = frame_quality_json(quality);
  EXPECT_TRUE(json["missing_part"].get<bool>());
  EXPECT_EQ(json["flags"][0]["group"], "head");
}

TEST_F(FrameQualityTest, RemovedLegIsFlaggedMissingEarsAreNot) {
  const FrameQuality leg = assess(scan_without({"RBLeg1"}));
  ASSERT_EQ(leg.flags.size(), 1u);
  EXPECT_EQ(leg.flags[0].group, "right_back_leg");
  EXPECT_LT(leg.group_coverage.at("right_back_leg"), 0.15);

  const FrameQuality ears = assess(scan_without({"LEar", "REar"}));
  EXPECT_TRUE(ears.flags.empty());
  EXPECT_LT(ears.part_coverage.at("LEar"), 0.5);
}

TEST_F(FrameQualityTest, ConfigErrorsNameTheKey) {
  const nlohmann::json bad_part = nlohmann::json::parse(R"({"groups": [{"name": "head", "parts": ["Hed"]}]})");
  try {
    parse_quality_config(bad_part, "q.json", *horse_);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("q.json: key 'groups[0].parts[0]'"), std::string::npos) << message;
    EXPECT_NE(message.find("Mouth"), std::string::npos) << message;  // The known parts are listed.
  }
  EXPECT_THROW(parse_quality_config(nlohmann::json::parse(R"({"groups": [{"name": "h", "parts": ["Head"],
      "min_coverage": 2}]})"),
                                    "q.json", *horse_),
               Error);
  EXPECT_THROW(parse_quality_config(nlohmann::json::parse(R"({"radius": 1})"), "q.json", *horse_), Error);
  EXPECT_THROW(assess_frame_quality(*horse_, posed_->topRows(10), scan_without({}),
                                    read_quality_config(shipped_quality_config_path(), *horse_)),
               Error);
}

}  // namespace
}  // namespace varen::registration

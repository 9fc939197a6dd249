// The default horse rig built in-process from the committed recipe (once per test suite): the
// regressor against the recipe's joints, the soles on the ground, recipe errors, and that a build
// gives the same bytes as tools/scripts/build-default-model.sh's build in its own process, even after
// the heap has been churned (the mesh once depended on the addresses CGAL's handles got).

#include "varen/tools/builder/horse_rig.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <vector>

#include "support/default_horse.h"
#include "varen/model/error.h"
#include "varen/model/io/model_files.h"
#include "varen/tools/builder/default_model_builder.h"
#include "varen/tools/builder/horse_recipe.h"

namespace varen::tools {
namespace {

using testing::default_horse_recipe;

// Leaves the heap the way a test binary's earlier tests do: many blocks of mixed sizes, every
// other one freed, so later allocations land in recycled holes in no particular address order.
std::vector<std::unique_ptr<char[]>> churn_heap() {
  std::vector<std::unique_ptr<char[]>> kept;
  for (int i = 0; i < 20000; ++i) {
    std::unique_ptr<char[]> block(new char[64 + (i * 7919) % 4096]);
    block[0] = static_cast<char>(i);
    if (i % 2 == 0) kept.push_back(std::move(block));
  }
  return kept;
}

class HorseRigBuild : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::vector<std::unique_ptr<char[]>> held = churn_heap();
    rig_ =
        new model::BodyModel(build_horse_rig(default_horse_recipe(), &report_, testing::default_horse_recipe_path()));
  }
  static void TearDownTestSuite() {
    delete rig_;
    rig_ = nullptr;
  }
  static const model::BodyModel& rig() { return *rig_; }
  static const HorseRigReport& report() { return report_; }

 private:
  static model::BodyModel* rig_;
  static HorseRigReport report_;
};

model::BodyModel* HorseRigBuild::rig_ = nullptr;
HorseRigReport HorseRigBuild::report_;

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_F(HorseRigBuild, RegressorReproducesTheRecipeJointsFromLowResolutionVertices) {
  const model::BodyModel& model = rig();
  const HorseRecipe recipe = parse_horse_recipe(default_horse_recipe());
  const Eigen::MatrixX3d joints = model.J_regressor * model.v_template;
  for (int j = 0; j < model.num_joints(); ++j)
    EXPECT_LT((joints.row(j).transpose() - recipe.joints[j].position).norm(), 1e-3) << model.joint_names[j];
  for (int j = 0; j < model.J_regressor.outerSize(); ++j) {
    int count = 0;
    for (model::SparseRowMatrix::InnerIterator it(model.J_regressor, j); it; ++it, ++count) {
      EXPECT_GT(it.value(), 0.0);
      EXPECT_LT(it.col(), model.low_res_vertex_count);
    }
    // A ring, not a single vertex or the whole body.
    EXPECT_GE(count, 4) << model.joint_names[j];
    EXPECT_LT(count, model.low_res_vertex_count / 4) << model.joint_names[j];
  }
}

TEST_F(HorseRigBuild, SolesTouchTheGroundAndTheReportMatchesTheModel) {
  const model::BodyModel& model = rig();
  EXPECT_GE(model.v_template.col(1).minCoeff(), -1e-6);
  for (const char* hoof : {"LFToe", "RFToe", "LBToe", "RBToe"}) {
    double lowest = 1e9;
    for (int v : model.parts.at(hoof)) lowest = std::min(lowest, model.v_template(v, 1));
    EXPECT_LT(lowest, 1e-4) << hoof;
  }
  EXPECT_EQ(report().low_res_vertices, model.low_res_vertex_count);
  EXPECT_EQ(report().full_res_vertices, model.num_vertices());
  EXPECT_LT(report().max_regressor_error, 1e-3);
  EXPECT_DOUBLE_EQ(report().withers_height, model.v_template(model.landmark_vertex("withers"), 1));
}

TEST(HorseRig, BadRecipeNamesTheKey) {
  nlohmann::json recipe = default_horse_recipe();
  recipe["skeleton"]["joints"][3]["parent"] = "Nope";
  try {
    build_horse_rig(recipe, nullptr, "bad.json");
    FAIL() << "expected varen::Error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("bad.json: key 'skeleton.joints[3].parent'"), std::string::npos)
        << error.what();
  }
  recipe = default_horse_recipe();
  recipe["surface"]["primitives"][0]["sections"][0] = {0.0, -0.1, 0.2};
  EXPECT_THROW(build_horse_rig(recipe, nullptr, "bad.json"), Error);
}

// The in-process build (after the heap churn) writes the bytes the script's build (a fresh
// process) wrote: the build is deterministic and independent of what ran before it.
TEST_F(HorseRigBuild, InProcessBuildIsByteIdenticalToTheScriptBuild) {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "varen_horse_rig_test";
  std::filesystem::create_directories(directory);
  const std::string library_copy = (directory / "library.npz").string();
  model::BodyModel complete = rig();
  complete_default_model(complete, default_horse_recipe(), nullptr, testing::default_horse_recipe_path());
  model::save_model_npz(complete, library_copy);
  const std::string library_bytes = read_bytes(library_copy);
  const std::string script_bytes = read_bytes(testing::built_default_horse_path());
  std::filesystem::remove_all(directory);
  EXPECT_GT(library_bytes.size(), 100000u);
  EXPECT_TRUE(library_bytes == script_bytes);
}

TEST(HorseRig, AMirroredJointHasItsOriginalsSkinReach) {
  const HorseRecipe recipe = parse_horse_recipe(default_horse_recipe(), "recipe.json");
  const RecipeJoint& left = recipe.joints[recipe.joint_index("LEar")];
  const RecipeJoint& right = recipe.joints[recipe.joint_index("REar")];
  EXPECT_TRUE(std::isfinite(left.skin_reach));
  EXPECT_EQ(right.skin_reach, left.skin_reach);
  EXPECT_FALSE(std::isfinite(recipe.joints[recipe.joint_index("Neck1")].skin_reach));
}

TEST(HorseRig, UnknownRecipeKeyNamesTheKeyPath) {
  const auto message_for = [](const nlohmann::json& recipe) -> std::string {
    try {
      parse_horse_recipe(recipe, "bad.json");
    } catch (const Error& error) {
      return error.what();
    }
    return "";
  };
  nlohmann::json recipe = default_horse_recipe();
  recipe["skeleton"]["joints"][3]["bone_end"] = "Neck";
  EXPECT_EQ(message_for(recipe).rfind("bad.json: key 'skeleton.joints[3].bone_end': unknown key (known: ", 0), 0u)
      << message_for(recipe);
  recipe = default_horse_recipe();
  recipe["muscle"] = nlohmann::json::object();
  EXPECT_EQ(message_for(recipe).rfind("bad.json: key 'muscle': unknown key (known: ", 0), 0u) << message_for(recipe);
  recipe = default_horse_recipe();
  recipe["units"] = "mm";
  EXPECT_EQ(message_for(recipe), "bad.json: key 'units': expected \"m\" (recipes are in metres), got \"mm\"");
  recipe = default_horse_recipe();
  recipe["version"] = 2;
  EXPECT_EQ(message_for(recipe), "bad.json: key 'version': expected recipe version 1, got 2");
  recipe = default_horse_recipe();
  recipe["skeleton"]["joints"][3]["skin_reach"] = 0.0;
  EXPECT_EQ(message_for(recipe),
            "bad.json: key 'skeleton.joints[3].skin_reach': expected a positive distance (metres)");
}

}  // namespace
}  // namespace varen::tools

// The default horse model as users get it: the file tools/scripts/build-default-model.sh writes into
// the build tree (rig, shape space, muscles, fixed vertices), loaded once per test suite.
// Topology at both resolutions, the low-resolution prefix, skinning weights, parts, size targets,
// landmarks, posing without self-intersections, the default-model lookup.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "support/default_horse.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/model_files.h"
#include "varen/tools/builder/horse_recipe.h"
#include "varen/tools/geometry/mesh_topology.h"

namespace varen::tools {
namespace {

using testing::default_horse_recipe;

class DefaultHorse : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = &testing::built_default_horse(); }
  static const model::BodyModel& horse() { return *model_; }

 private:
  static const model::BodyModel* model_;
};

const model::BodyModel* DefaultHorse::model_ = nullptr;

Eigen::MatrixX3d low_vertices(const model::BodyModel& model) {
  return model.v_template.topRows(model.low_res_vertex_count);
}

TEST_F(DefaultHorse, BothResolutionsAreClosedManifoldGenusZero) {
  const model::BodyModel& model = horse();
  for (const bool low : {true, false}) {
    const MeshTopology topology =
        low ? mesh_topology(low_vertices(model), model.faces_low) : mesh_topology(model.v_template, model.faces);
    SCOPED_TRACE(low ? "low resolution" : "full resolution");
    EXPECT_TRUE(topology.manifold);
    EXPECT_TRUE(topology.closed);
    EXPECT_EQ(topology.components, 1);
    EXPECT_EQ(topology.euler_characteristic, 2);
    EXPECT_EQ(topology.genus, 0);
    EXPECT_EQ(topology.unreferenced_vertices, 0);
  }
}

TEST_F(DefaultHorse, ResolutionsHaveTheWantedSizesAndTheLowOneIsThePrefix) {
  const model::BodyModel& model = horse();
  const int wanted = default_horse_recipe()["mesh"]["low_res_vertices"].get<int>();
  EXPECT_NEAR(model.low_res_vertex_count, wanted, 0.05 * wanted);
  // One midpoint subdivision of a closed mesh: V_full = V + E = V + 3F/2 and four times the faces.
  EXPECT_EQ(model.faces.rows(), 4 * model.faces_low.rows());
  EXPECT_EQ(model.num_vertices(), model.low_res_vertex_count + 3 * model.faces_low.rows() / 2);
  EXPECT_LT(model.faces_low.maxCoeff(), model.low_res_vertex_count);
  // The corners of each low-resolution face are corners of its children in the full mesh.
  for (Eigen::Index f = 0; f < model.faces_low.rows(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(model.faces(4 * f + k, k), model.faces_low(f, k));
}

TEST_F(DefaultHorse, NoSelfIntersectionsAtRest) {
  const model::BodyModel& model = horse();
  EXPECT_FALSE(mesh_self_intersects(low_vertices(model), model.faces_low));
  EXPECT_FALSE(mesh_self_intersects(model.v_template, model.faces));
}

TEST_F(DefaultHorse, HasTheVarenJointsInOrderWithParentsListedFirst) {
  const std::vector<std::string> varen = {
      "Pelvis", "Spine",  "Spine1", "Spine2", "LScapula", "RScapula", "LFLeg1", "LFLeg2", "LFLeg3", "LFLeg4",
      "LFToe",  "RFLeg1", "RFLeg2", "RFLeg3", "RFLeg4",   "RFToe",    "LBLeg1", "LBLeg2", "LBLeg3", "LBLeg4",
      "LBToe",  "RBLeg1", "RBLeg2", "RBLeg3", "RBLeg4",   "RBToe",    "Neck",   "Neck1",  "Neck2",  "Head",
      "Tail1",  "Tail2",  "Tail3",  "Tail4",  "Tail5",    "Mouth",    "LEar",   "REar"};
  const model::BodyModel& model = horse();
  EXPECT_EQ(model.joint_names, varen);
  EXPECT_EQ(model.parents[0], -1);
  for (int j = 1; j < model.num_joints(); ++j) EXPECT_LT(model.parents[j], j);
  EXPECT_EQ(model.parents[model.joint_index("LFLeg1")], model.joint_index("LScapula"));
  EXPECT_EQ(model.parents[model.joint_index("RBLeg1")], model.joint_index("Pelvis"));
  EXPECT_EQ(model.parents[model.joint_index("Mouth")], model.joint_index("Head"));
  EXPECT_EQ(model.parents[model.joint_index("Tail1")], model.joint_index("Pelvis"));
}

TEST_F(DefaultHorse, SkinningWeightsArePartitionOfUnityWithAtMostFourInfluences) {
  const model::SparseRowMatrix& weights = horse().lbs_weights;
  for (int v = 0; v < weights.outerSize(); ++v) {
    double sum = 0.0;
    int count = 0;
    for (model::SparseRowMatrix::InnerIterator it(weights, v); it; ++it) {
      EXPECT_GE(it.value(), 0.0);
      sum += it.value();
      ++count;
    }
    ASSERT_LE(count, 4) << "vertex " << v;
    ASSERT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
  }
}

TEST_F(DefaultHorse, EveryVertexIsInExactlyOnePartNamedForItsDominantJoint) {
  const model::BodyModel& model = horse();
  std::vector<int> owner(model.num_vertices(), -1);
  for (const auto& [name, ids] : model.parts) {
    const int joint = model.joint_index(name);
    for (int v : ids) {
      ASSERT_EQ(owner[v], -1) << "vertex " << v << " in two parts";
      owner[v] = joint;
      double best = 0.0;
      for (model::SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it) best = std::max(best, it.value());
      EXPECT_EQ(model.lbs_weights.coeff(v, joint), best);
    }
  }
  for (int v = 0; v < model.num_vertices(); ++v) ASSERT_GE(owner[v], 0) << "vertex " << v << " in no part";
  // Every joint moves some skin of its own: an empty part (Spine2 once lost the withers to the
  // scapulae) leaves its bone without a region to bend, seed muscles in or colour.
  for (const std::string& name : model.joint_names) {
    ASSERT_TRUE(model.parts.count(name)) << name;
    EXPECT_GE(model.parts.at(name).size(), 20u) << name;
  }
  // The parts of the distal joints sit where the anatomy puts them.
  auto part_min_y = [&](const std::string& name) {
    double lowest = 1e9;
    for (int v : model.parts.at(name)) lowest = std::min(lowest, model.v_template(v, 1));
    return lowest;
  };
  EXPECT_LT(part_min_y("LFToe"), 0.01);
  EXPECT_LT(part_min_y("RBToe"), 0.01);
  EXPECT_GT(part_min_y("LEar"), 1.65);  // Above the eyes.
}

// The ears' bones sit beside the crest, nearer to its top than the neck's own bones, which run
// low in the neck: without their skin reach the ears took the crest as part of them, and the
// crest flapped with the ears.
TEST_F(DefaultHorse, TheEarsMoveNoSkinOfTheCrest) {
  const model::BodyModel& model = horse();
  const HorseRecipe recipe = parse_horse_recipe(default_horse_recipe(), "recipe.json");
  for (const char* ear : {"LEar", "REar"}) {
    const RecipeJoint& bone = recipe.joints[recipe.joint_index(ear)];
    ASSERT_TRUE(std::isfinite(bone.skin_reach)) << ear;
    const Eigen::Vector3d axis = bone.bone_end - bone.position;
    for (int v : model.parts.at(ear)) {
      const Eigen::Vector3d p = model.v_template.row(v).transpose();
      const double t = std::clamp((p - bone.position).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
      EXPECT_LE((bone.position + t * axis - p).norm(), 2.0 * bone.skin_reach) << "vertex " << v << " of " << ear;
    }
  }
  const int left = model.joint_index("LEar"), right = model.joint_index("REar");
  for (const char* part : {"Neck", "Neck1"}) {
    for (int v : model.parts.at(part)) {
      ASSERT_EQ(model.lbs_weights.coeff(v, left) + model.lbs_weights.coeff(v, right), 0.0)
          << "vertex " << v << " of " << part;
    }
  }
}

TEST_F(DefaultHorse, MeetsTheRecipeSizeTargetsAndStandsOnTheGround) {
  const model::BodyModel& model = horse();
  const auto& targets = default_horse_recipe()["targets"];
  const double tolerance = targets["tolerance"].get<double>();
  EXPECT_NEAR(model.v_template(model.landmark_vertex("withers"), 1), targets["withers_height"].get<double>(),
              tolerance);
  const double length = model.v_template(model.landmark_vertex("lshoulder_point"), 0) -
                        model.v_template(model.landmark_vertex("lbuttock_point"), 0);
  EXPECT_NEAR(length, targets["body_length"].get<double>(), tolerance);
  EXPECT_GE(model.v_template.col(1).minCoeff(), -1e-6);
  // The template is the mean of prototypes that each stand on y = 0 on their own lowest sole
  // vertex, so the mean's soles touch the ground to within a millimetre, not exactly.
  for (const char* hoof : {"LFToe", "RFToe", "LBToe", "RBToe"}) {
    double lowest = 1e9;
    for (int v : model.parts.at(hoof)) lowest = std::min(lowest, model.v_template(v, 1));
    EXPECT_LT(lowest, 1e-3) << hoof;
  }
  for (const char* tip : {"lfront_foot_tip", "rfront_foot_tip", "lback_foot_tip", "rback_foot_tip"})
    EXPECT_LT(model.v_template(model.landmark_vertex(tip), 1), 0.01) << tip;
}

TEST_F(DefaultHorse, LandmarksAreLowResolutionVerticesOnTheRightSide) {
  const model::BodyModel& model = horse();
  for (const char* name : {"lfront_foot_tip", "rfront_foot_tip", "lback_foot_tip", "rback_foot_tip", "lear_tip",
                           "rear_tip", "tail_tip", "withers", "nose", "leye", "reye"})
    EXPECT_LT(model.landmark_vertex(name), model.low_res_vertex_count) << name;
  auto at = [&](const char* name) { return Eigen::Vector3d(model.v_template.row(model.landmark_vertex(name))); };
  // Left is -z in the model frame (x forward, y up).
  EXPECT_LT(at("lear_tip").z(), 0.0);
  EXPECT_GT(at("rear_tip").z(), 0.0);
  EXPECT_LT(at("lfront_foot_tip").z(), 0.0);
  EXPECT_GT(at("rback_foot_tip").z(), 0.0);
  EXPECT_GT(at("lfront_foot_tip").x(), at("lback_foot_tip").x() + 0.9);
  EXPECT_GT(at("nose").x(), at("leye").x());
  EXPECT_LT(at("tail_tip").x(), at("lbuttock_point").x());
  EXPECT_GT(at("lear_tip").y(), at("withers").y());
}

// Flexion in the physiological direction of each major joint (about the lateral z axis; positive
// swings a downward bone forwards), 30 degrees. The scapulae are not in the list: the shoulder
// blade is held to the chest by muscle, not a joint, and rotates about +-15 degrees in the stride;
// they are flexed by 15 degrees (factor 0.5).
TEST_F(DefaultHorse, ThirtyDegreesOnEachMajorJointKeepsTheSkinFreeOfSelfIntersections) {
  const model::BodyModel& model = horse();
  const std::vector<std::pair<std::string, double>> flexions = {
      {"Spine", 1.0},   {"Spine1", 1.0},  {"Spine2", 1.0},  {"LScapula", -0.5}, {"RScapula", -0.5}, {"LFLeg1", -1.0},
      {"LFLeg2", 1.0},  {"LFLeg3", -1.0}, {"LFLeg4", -1.0}, {"LFToe", -1.0},    {"RFLeg1", -1.0},   {"RFLeg2", 1.0},
      {"RFLeg3", -1.0}, {"RFLeg4", -1.0}, {"RFToe", -1.0},  {"LBLeg1", -1.0},   {"LBLeg2", -1.0},   {"LBLeg3", 1.0},
      {"LBLeg4", -1.0}, {"LBToe", -1.0},  {"RBLeg1", -1.0}, {"RBLeg2", -1.0},   {"RBLeg3", 1.0},    {"RBLeg4", -1.0},
      {"RBToe", -1.0},  {"Neck", -1.0},   {"Neck1", -1.0},  {"Neck2", -1.0},    {"Head", -1.0},     {"Tail1", -1.0}};
  for (const auto& [joint, sign] : flexions) {
    model::Params params = model::Params::zero(model);
    params.body_pose.row(model.joint_index(joint) - 1) = Eigen::Vector3d(0.0, 0.0, sign * M_PI / 6.0);
    const Eigen::MatrixX3d posed = model::evaluate(model, params).vertices;
    EXPECT_FALSE(mesh_self_intersects(posed, model.faces))
        << joint << " flexed by " << std::abs(sign) * 30 << " degrees";
  }
}

// tools/scripts/build-default-model.sh puts the model where the default-model lookup finds it, whatever
// the working directory.
TEST_F(DefaultHorse, DefaultModelLookupFindsTheBuiltModelFromAnyDirectory) {
  const std::filesystem::path built = testing::built_default_horse_path();
  ASSERT_TRUE(std::filesystem::exists(built));
  const std::filesystem::path previous = std::filesystem::current_path();
  std::filesystem::current_path(std::filesystem::temp_directory_path());
  const char* configured = std::getenv("VAREN_MODEL");
  const std::string saved = configured ? configured : "";
  unsetenv("VAREN_MODEL");
  const std::string found = model::default_model_path();
  const std::string info = "cd / && " + std::string(VAREN_CLI) + " model info > /dev/null";
  const int info_status = std::system(info.c_str());
  if (!saved.empty()) setenv("VAREN_MODEL", saved.c_str(), 1);
  std::filesystem::current_path(previous);
  EXPECT_TRUE(std::filesystem::equivalent(found, built)) << found;
  EXPECT_EQ(info_status, 0) << info;
  EXPECT_EQ(model::load_model(found).name, "horse-default");
}

}  // namespace
}  // namespace varen::tools

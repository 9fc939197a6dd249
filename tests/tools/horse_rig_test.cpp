// The default horse rig built from the committed recipe: topology at both resolutions, the
// low-resolution prefix, skinning weights, joint regressor, size targets, hooves on the ground,
// landmarks, posing without self-intersections, determinism. The rig is built once per binary.

#include "varen/tools/horse_rig.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/model_files.h"
#include "varen/tools/default_model_builder.h"
#include "varen/tools/horse_recipe.h"
#include "varen/tools/mesh_topology.h"

namespace varen::tools {
namespace {

const std::string kRecipePath = std::string(VAREN_SOURCE_DIR) + "/share/models/horse-default/recipe.json";

const nlohmann::json& recipe_json() {
  static const nlohmann::json recipe = read_recipe(kRecipePath);
  return recipe;
}

struct BuiltRig {
  model::BodyModel model;
  HorseRigReport report;
};

const BuiltRig& rig() {
  static const BuiltRig built = [] {
    BuiltRig result;
    result.model = build_horse_rig(recipe_json(), &result.report, kRecipePath);
    return result;
  }();
  return built;
}

Eigen::MatrixX3d low_vertices(const model::BodyModel& model) { return model.v_template.topRows(model.low_res_vertex_count); }

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(HorseRig, BothResolutionsAreClosedManifoldGenusZero) {
  const model::BodyModel& model = rig().model;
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

TEST(HorseRig, ResolutionsHaveTheWantedSizesAndTheLowOneIsThePrefix) {
  const model::BodyModel& model = rig().model;
  const int wanted = recipe_json()["mesh"]["low_res_vertices"].get<int>();
  EXPECT_NEAR(model.low_res_vertex_count, wanted, 0.05 * wanted);
  // One midpoint subdivision of a closed mesh: V_full = V + E = V + 3F/2 and four times the faces.
  EXPECT_EQ(model.faces.rows(), 4 * model.faces_low.rows());
  EXPECT_EQ(model.num_vertices(), model.low_res_vertex_count + 3 * model.faces_low.rows() / 2);
  EXPECT_LT(model.faces_low.maxCoeff(), model.low_res_vertex_count);
  // The corners of each low-resolution face are corners of its children in the full mesh.
  for (Eigen::Index f = 0; f < model.faces_low.rows(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(model.faces(4 * f + k, k), model.faces_low(f, k));
}

TEST(HorseRig, NoSelfIntersectionsAtRest) {
  const model::BodyModel& model = rig().model;
  EXPECT_FALSE(mesh_self_intersects(low_vertices(model), model.faces_low));
  EXPECT_FALSE(mesh_self_intersects(model.v_template, model.faces));
}

TEST(HorseRig, HasTheVarenJointsInOrderWithParentsListedFirst) {
  const std::vector<std::string> varen = {
      "Pelvis", "Spine",  "Spine1", "Spine2", "LScapula", "RScapula", "LFLeg1", "LFLeg2", "LFLeg3", "LFLeg4",
      "LFToe",  "RFLeg1", "RFLeg2", "RFLeg3", "RFLeg4",   "RFToe",    "LBLeg1", "LBLeg2", "LBLeg3", "LBLeg4",
      "LBToe",  "RBLeg1", "RBLeg2", "RBLeg3", "RBLeg4",   "RBToe",    "Neck",   "Neck1",  "Neck2",  "Head",
      "Tail1",  "Tail2",  "Tail3",  "Tail4",  "Tail5",    "Mouth",    "LEar",   "REar"};
  const model::BodyModel& model = rig().model;
  EXPECT_EQ(model.joint_names, varen);
  EXPECT_EQ(model.parents[0], -1);
  for (int j = 1; j < model.num_joints(); ++j) EXPECT_LT(model.parents[j], j);
  EXPECT_EQ(model.parents[model.joint_index("LFLeg1")], model.joint_index("LScapula"));
  EXPECT_EQ(model.parents[model.joint_index("RBLeg1")], model.joint_index("Pelvis"));
  EXPECT_EQ(model.parents[model.joint_index("Mouth")], model.joint_index("Head"));
  EXPECT_EQ(model.parents[model.joint_index("Tail1")], model.joint_index("Pelvis"));
}

TEST(HorseRig, SkinningWeightsArePartitionOfUnityWithAtMostFourInfluences) {
  const model::SparseRowMatrix& weights = rig().model.lbs_weights;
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

TEST(HorseRig, EveryVertexIsInExactlyOnePartNamedForItsDominantJoint) {
  const model::BodyModel& model = rig().model;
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

TEST(HorseRig, RegressorReproducesTheRecipeJointsFromLowResolutionVertices) {
  const model::BodyModel& model = rig().model;
  const HorseRecipe recipe = parse_horse_recipe(recipe_json());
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

TEST(HorseRig, MeetsTheRecipeSizeTargetsAndStandsOnTheGround) {
  const model::BodyModel& model = rig().model;
  const auto& targets = recipe_json()["targets"];
  const double tolerance = targets["tolerance"].get<double>();
  EXPECT_NEAR(model.v_template(model.landmark_vertex("withers"), 1), targets["withers_height"].get<double>(), tolerance);
  const double length = model.v_template(model.landmark_vertex("lshoulder_point"), 0) -
                        model.v_template(model.landmark_vertex("lbuttock_point"), 0);
  EXPECT_NEAR(length, targets["body_length"].get<double>(), tolerance);
  EXPECT_GE(model.v_template.col(1).minCoeff(), -1e-6);
  for (const char* hoof : {"LFToe", "RFToe", "LBToe", "RBToe"}) {
    double lowest = 1e9;
    for (int v : model.parts.at(hoof)) lowest = std::min(lowest, model.v_template(v, 1));
    EXPECT_LT(lowest, 1e-4) << hoof;
  }
  for (const char* tip : {"lfront_foot_tip", "rfront_foot_tip", "lback_foot_tip", "rback_foot_tip"})
    EXPECT_LT(model.v_template(model.landmark_vertex(tip), 1), 0.01) << tip;
}

TEST(HorseRig, LandmarksAreLowResolutionVerticesOnTheRightSide) {
  const model::BodyModel& model = rig().model;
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
TEST(HorseRig, ThirtyDegreesOnEachMajorJointKeepsTheSkinFreeOfSelfIntersections) {
  const model::BodyModel& model = rig().model;
  const std::vector<std::pair<std::string, double>> flexions = {
      {"Spine", 1.0},   {"Spine1", 1.0},  {"Spine2", 1.0},  {"LScapula", -0.5}, {"RScapula", -0.5},
      {"LFLeg1", -1.0}, {"LFLeg2", 1.0},  {"LFLeg3", -1.0}, {"LFLeg4", -1.0},  {"LFToe", -1.0},
      {"RFLeg1", -1.0}, {"RFLeg2", 1.0},  {"RFLeg3", -1.0}, {"RFLeg4", -1.0},  {"RFToe", -1.0},
      {"LBLeg1", -1.0}, {"LBLeg2", -1.0}, {"LBLeg3", 1.0},  {"LBLeg4", -1.0},  {"LBToe", -1.0},
      {"RBLeg1", -1.0}, {"RBLeg2", -1.0}, {"RBLeg3", 1.0},  {"RBLeg4", -1.0},  {"RBToe", -1.0},
      {"Neck", -1.0},   {"Neck1", -1.0},  {"Neck2", -1.0},  {"Head", -1.0},    {"Tail1", -1.0}};
  for (const auto& [joint, sign] : flexions) {
    model::Params params = model::Params::zero(model);
    params.body_pose.row(model.joint_index(joint) - 1) = Eigen::Vector3d(0.0, 0.0, sign * M_PI / 6.0);
    const Eigen::MatrixX3d posed = model::evaluate(model, params).vertices;
    EXPECT_FALSE(mesh_self_intersects(posed, model.faces)) << joint << " flexed by " << std::abs(sign) * 30 << " degrees";
  }
}

TEST(HorseRig, BadRecipeNamesTheKey) {
  nlohmann::json recipe = recipe_json();
  recipe["skeleton"]["joints"][3]["parent"] = "Nope";
  try {
    build_horse_rig(recipe, nullptr, "bad.json");
    FAIL() << "expected varen::Error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("bad.json: key 'skeleton.joints[3].parent'"), std::string::npos) << error.what();
  }
  recipe = recipe_json();
  recipe["surface"]["primitives"][0]["sections"][0] = {0.0, -0.1, 0.2};
  EXPECT_THROW(build_horse_rig(recipe, nullptr, "bad.json"), Error);
}

// The CLI build (another process) writes the same bytes as this process's build.
TEST(HorseRig, CommandLineBuildIsByteIdenticalToTheLibraryBuild) {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "varen_horse_rig_test";
  std::filesystem::create_directories(directory);
  const std::string library_copy = (directory / "library.npz").string();
  const std::string cli_copy = (directory / "cli.npz").string();
  model::BodyModel complete = rig().model;
  complete_default_model(complete, recipe_json(), nullptr, kRecipePath);
  model::save_model_npz(complete, library_copy);
  const std::string command = std::string(VAREN_CLI) + " model build --quiet --recipe " + kRecipePath + " --out " + cli_copy;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const std::string library_bytes = read_bytes(library_copy);
  EXPECT_GT(library_bytes.size(), 100000u);
  EXPECT_TRUE(library_bytes == read_bytes(cli_copy));
  std::filesystem::remove_all(directory);
}

// tools/build-default-model.sh puts the model where the default-model lookup finds it, whatever
// the working directory.
TEST(HorseRig, DefaultModelLookupFindsTheBuiltModelFromAnyDirectory) {
  const std::string script = std::string(VAREN_SOURCE_DIR) + "/tools/build-default-model.sh " + VAREN_BINARY_DIR + " > /dev/null";
  ASSERT_EQ(std::system(script.c_str()), 0) << script;
  const std::filesystem::path built = std::filesystem::path(VAREN_BINARY_DIR) / "share/models/horse-default/model.npz";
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

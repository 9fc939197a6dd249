#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/registration/schedule.h"

namespace varen::registration {
namespace {

using nlohmann::json;

model::BodyModel varen_named_model() {
  testing::RandomModelSpec spec = testing::RandomModelSpec::small();
  spec.joint_names = testing::varen_joint_names();
  spec.parents = testing::varen_parents();
  spec.with_muscles = false;
  return testing::make_random_model(spec);
}

json minimal() {
  return json::parse(R"({"joint_prior_weights": {"Tail1": 5, "LEar": 0.2, "LFLeg2": [3, 2, 0.5]},
    "stages": [{"name": "rigid", "free": ["global_orient", "transl"], "weights": {"scan_to_mesh": 1}},
               {"name": "pose", "free": ["body_pose", "betas"], "resolution": "full", "max_distance_mm": 20,
                "weights": {"mesh_to_scan": 2, "pose_prior": 3}}]})");
}

std::string error_of(const json& document, const model::BodyModel& model) {
  try {
    parse_schedule(document, "s.json", model);
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

TEST(Schedule, ParsesStagesWeightsAndJointNames) {
  const model::BodyModel model = varen_named_model();
  const Schedule s = parse_schedule(minimal(), "s.json", model);
  ASSERT_EQ(s.stages.size(), 2u);
  EXPECT_TRUE(s.stages[0].free_global_orient && s.stages[0].free_transl && !s.stages[0].free_betas);
  EXPECT_TRUE(s.stages[0].free_joints.empty());
  EXPECT_EQ(s.stages[1].free_joints.size(), static_cast<size_t>(model.num_joints() - 1));
  EXPECT_EQ(s.stages[1].resolution, model::Resolution::Full);
  EXPECT_DOUBLE_EQ(s.stages[1].max_distance, 0.02);
  EXPECT_DOUBLE_EQ(s.stages[1].weights.pose_prior, 3.0);
  EXPECT_EQ(s.joint_prior_weights[static_cast<size_t>(model.joint_index("Tail1"))], Eigen::Vector3d::Constant(5.0));
  EXPECT_EQ(s.joint_prior_weights[static_cast<size_t>(model.joint_index("Spine"))], Eigen::Vector3d::Ones());
  EXPECT_EQ(s.joint_prior_weights[static_cast<size_t>(model.joint_index("LFLeg2"))], Eigen::Vector3d(3.0, 2.0, 0.5));
  EXPECT_EQ(s.stages[1].tolerance, 0.0);  // Every update unless a tolerance is given.
  json with_tolerance = minimal();
  with_tolerance["stages"][1]["tolerance_mm"] = 0.5;
  EXPECT_DOUBLE_EQ(parse_schedule(with_tolerance, "s.json", model).stages[1].tolerance, 5e-4);
  with_tolerance["stages"][1]["tolerance_mm"] = -1;
  EXPECT_NE(error_of(with_tolerance, model).find("stages[1].tolerance_mm"), std::string::npos)
      << error_of(with_tolerance, model);
  EXPECT_EQ(s.landmark_tolerance, 0.0);  // Landmarks pulled onto their annotations unless given.
  json with_landmark_tolerance = minimal();
  with_landmark_tolerance["landmark_tolerance_mm"] = 30;
  EXPECT_DOUBLE_EQ(parse_schedule(with_landmark_tolerance, "s.json", model).landmark_tolerance, 0.03);
  with_landmark_tolerance["landmark_tolerance_mm"] = -1;
  EXPECT_NE(error_of(with_landmark_tolerance, model).find("key 'landmark_tolerance_mm': expected a number >= 0"),
            std::string::npos)
      << error_of(with_landmark_tolerance, model);
}

TEST(Schedule, ParsesLimbRestartsTopJointFirstInRadians) {
  const model::BodyModel model = varen_named_model();
  EXPECT_EQ(parse_schedule(minimal(), "s.json", model).limb_restarts.trigger, 0.0);  // Off unless given.
  json doc = minimal();
  doc["limb_restarts"] = json::parse(
      R"({"trigger_mm": 25, "cap_mm": 40, "passes": 3, "scan_samples": 500, "axis": "z", "limbs": [{"LFLeg3": [90], "LFLeg1": [-30, 30]}]})");
  const LimbRestarts restarts = parse_schedule(doc, "s.json", model).limb_restarts;
  EXPECT_DOUBLE_EQ(restarts.trigger, 0.025);
  EXPECT_DOUBLE_EQ(restarts.cap, 0.04);
  EXPECT_EQ(restarts.passes, 3);
  EXPECT_EQ(restarts.scan_samples, 500);
  ASSERT_EQ(restarts.limbs.size(), 1u);
  EXPECT_EQ(restarts.limbs[0].joints, (std::vector<int>{model.joint_index("LFLeg1"), model.joint_index("LFLeg3")}));
  EXPECT_EQ(restarts.limbs[0].axis, 2);
  ASSERT_EQ(restarts.limbs[0].angles[0].size(), 2u);
  EXPECT_NEAR(restarts.limbs[0].angles[0][1], 0.5235987755982988, 1e-15);
  EXPECT_NEAR(restarts.limbs[0].angles[1][0], 1.5707963267948966, 1e-15);
  for (const auto& [key, value, where] : std::vector<std::tuple<std::string, json, std::string>>{
           {"cap_mm", 0, "limb_restarts.cap_mm"},
           {"passes", 0, "limb_restarts.passes"},
           {"scan_samples", -1, "limb_restarts.scan_samples"},
           {"limbs", json::parse(R"([{"LFLeg1": []}])"), "limb_restarts.limbs[0].LFLeg1"},
           {"limbs", json::parse(R"([{"Wing": [10]}])"), "limb_restarts.limbs[0].Wing"},
           {"limbs", json::parse(R"([{"Pelvis": [10]}])"), "limb_restarts.limbs[0].Pelvis"}}) {
    json bad = doc;
    bad["limb_restarts"][key] = value;
    EXPECT_NE(error_of(bad, model).find(where), std::string::npos) << key << ": " << error_of(bad, model);
  }
}

TEST(Schedule, UnknownJointTermOrKeyFailsNamingFileAndKey) {
  const model::BodyModel model = varen_named_model();
  json doc = minimal();
  doc["joint_prior_weights"]["Trunk"] = 1;
  EXPECT_EQ(error_of(doc, model).rfind(
                "s.json: key 'joint_prior_weights.Trunk': unknown joint 'Trunk' of model 'random-small' (known: Pelvis, "
                "Spine,",
                0),
            0u)
      << error_of(doc, model);
  doc = minimal();
  doc["joint_prior_weights"]["LFLeg2"] = json::array({1, 2});
  EXPECT_NE(error_of(doc, model).find("key 'joint_prior_weights.LFLeg2': expected a number or [x, y, z]"),
            std::string::npos)
      << error_of(doc, model);
  doc = minimal();
  doc["joint_prior_weights"]["LFLeg2"] = json::array({1, -2, 1});
  EXPECT_NE(error_of(doc, model).find("key 'joint_prior_weights.LFLeg2[1]': expected a number >= 0"), std::string::npos)
      << error_of(doc, model);
  doc = minimal();
  doc["stages"][1]["free"].push_back("LHorn");
  EXPECT_NE(error_of(doc, model).find("key 'stages[1].free': unknown joint 'LHorn'"), std::string::npos);
  doc = minimal();
  doc["stages"][0]["weights"]["edge_length"] = 1;
  EXPECT_NE(error_of(doc, model).find("key 'stages[0].weights.edge_length': unknown key"), std::string::npos);
  doc = minimal();
  doc["stages"][0]["iterations"] = 1;
  EXPECT_NE(error_of(doc, model).find("key 'stages[0].iterations': unknown key"), std::string::npos);
  doc = minimal();
  doc["stages"][0]["weights"]["scan_to_mesh"] = -1;
  EXPECT_NE(error_of(doc, model).find("key 'stages[0].weights.scan_to_mesh': expected a number >= 0"),
            std::string::npos);
  doc = minimal();
  doc["stages"][0]["resolution"] = "medium";
  EXPECT_NE(error_of(doc, model).find("key 'stages[0].resolution'"), std::string::npos);
  doc = minimal();
  doc["stages"] = json::array();
  EXPECT_NE(error_of(doc, model).find("key 'stages'"), std::string::npos);
}

TEST(Schedule, ShippedConfigsReadForAVarenNamedModel) {
  const model::BodyModel model = varen_named_model();
  for (const char* name : {"prototype", "tracking"}) {
    const Schedule s = read_schedule(shipped_schedule_path(name), model);
    EXPECT_GE(s.stages.size(), 2u) << name;
    // Rigid alignment or the pose prior fading: the prior's weight never increases over the stages.
    for (size_t k = 1; k < s.stages.size(); ++k)
      if (s.stages[k - 1].weights.pose_prior > 0) {
        EXPECT_LE(s.stages[k].weights.pose_prior, s.stages[k - 1].weights.pose_prior);
      }
  }
  EXPECT_TRUE(read_schedule(shipped_schedule_path("prototype"), model).stages[0].free_joints.empty());
}

TEST(Schedule, MissingFileAndInvalidJsonAreErrors) {
  const model::BodyModel model = varen_named_model();
  EXPECT_THROW(read_schedule("/nonexistent/schedule.json", model), Error);
}

TEST(Schedule, FileErrorsNameTheFileAndTheKey) {
  const model::BodyModel model = varen_named_model();
  const std::string path = (std::filesystem::temp_directory_path() / "varen_schedule_test.json").string();
  const auto message_for = [&](const std::string& text) -> std::string {
    std::ofstream(path) << text;
    try {
      read_schedule(path, model);
    } catch (const Error& error) {
      return error.what();
    }
    return "";
  };
  EXPECT_EQ(message_for(R"({"stages": [{"free": ["transl"], "weights": {"landmarks": 1, "landmarks": 2}}]})"),
            path + ": key 'stages[0].weights.landmarks': duplicate key");
  EXPECT_EQ(message_for(R"({"robust_scale_mm": 1e400, "stages": []})")
                .rfind(path + ": key 'robust_scale_mm': invalid JSON: number overflow", 0),
            0u);
  EXPECT_EQ(message_for(R"({"stages": [{"free": ["transl"], )").rfind(path + ": key 'stages[0]': invalid JSON", 0), 0u);
  EXPECT_EQ(message_for(R"({"robust_loss": "tukey", "stages": []})"),
            path + ": key 'robust_loss': unknown robust loss 'tukey' (known: none, huber, cauchy, soft_l1)");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace varen::registration

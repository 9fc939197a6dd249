// Landmark definitions by rule (share/configs/landmarks.json): on the default horse with its own
// landmarks removed, the shipped rules pick the vertices the builder gave it; a model's own
// landmarks win over the shipped rules; edited definitions replace them.

#include "varen/model/landmark_rules.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "scratch_dir.h"
#include "support/default_horse.h"
#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/model/io/model_preparation.h"
#include "varen/model/model_frame.h"

namespace varen::model {
namespace {

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(LandmarkRules, TheShippedRulesPickTheDefaultHorsesOwnLandmarks) {
  const BodyModel& horse = testing::built_default_horse();
  ASSERT_EQ(horse.landmarks.size(), 13u);
  BodyModel bare = horse;
  bare.landmarks.clear();
  const PreparedModel prepared = prepare_model(bare, "bare", {});
  EXPECT_TRUE(prepared.skipped_landmarks.empty());
  for (const auto& [name, vertex] : horse.landmarks) {
    ASSERT_TRUE(prepared.model.landmarks.count(name)) << name;
    EXPECT_EQ(prepared.model.landmarks.at(name), vertex) << name;
    EXPECT_EQ(prepared.landmark_origins.at(name), LandmarkOrigin::Rule) << name;
  }
}

TEST(LandmarkRules, TheRulesWorkInAnyFileFrame) {
  // The rules are resolved after the model is turned into the canonical frame, so a file in
  // VAREN's frame (z up) gets the same vertices.
  const BodyModel& horse = testing::built_default_horse();
  BodyModel file = rotate_model(horse, canonical_rotation(parse_model_axes("x-forward,z-up", "t")).transpose());
  file.own_to_canonical.setIdentity();
  file.landmarks.clear();
  EXPECT_EQ(prepare_model(file, "varen-frame", {}).model.landmarks, horse.landmarks);
}

TEST(LandmarkRules, TheModelsOwnLandmarksWinOverTheShippedRules) {
  BodyModel horse = testing::built_default_horse();
  horse.landmarks["nose"] = 7;
  const PreparedModel prepared = prepare_model(horse, "horse", {});
  EXPECT_EQ(prepared.model.landmarks.at("nose"), 7);
  EXPECT_EQ(prepared.landmark_origins.at("nose"), LandmarkOrigin::Model);
}

TEST(LandmarkRules, EditedDefinitionsReplaceTheModelsOwn) {
  const BodyModel& horse = testing::built_default_horse();
  const testing::ScratchDir dir;
  const std::string path = dir.file("landmarks.json");
  write_landmark_definitions(path, horse);
  // Read back as written: one vertex rule per landmark, the same vertices.
  ModelPreparationOptions options;
  options.landmark_definitions = path;
  EXPECT_EQ(prepare_model(horse, "horse", options).model.landmarks, horse.landmarks);
  // Edited: the nose moved to vertex 5, and a landmark added.
  write_text(path, R"({"landmarks": {"nose": {"vertex": {"horse-default": 5}},
                       "poll": {"parts": ["Head"], "extreme": {"up": 1.0, "forward": -0.2}}}})");
  const PreparedModel edited = prepare_model(horse, "horse", options);
  EXPECT_EQ(edited.model.landmarks.at("nose"), 5);
  EXPECT_EQ(edited.landmark_origins.at("nose"), LandmarkOrigin::Rule);
  EXPECT_EQ(edited.model.landmarks.at("withers"), horse.landmarks.at("withers"));
  const int poll = edited.model.landmarks.at("poll");
  EXPECT_LT(poll, horse.low_res_vertex_count);
  EXPECT_TRUE(std::count(horse.parts.at("Head").begin(), horse.parts.at("Head").end(), poll));
}

TEST(LandmarkRules, RulesAModelCannotUseAreSkippedAndListed) {
  // The random test model: no toes, scapulae or tail of the horse's names, so its frame is only
  // assumed and the direction rules do not apply to it; it keeps its three own landmarks.
  const BodyModel random = testing::make_random_model(testing::RandomModelSpec::small());
  ASSERT_EQ(random.landmarks.size(), 3u);
  const PreparedModel assumed = prepare_model(random, "random", {});
  EXPECT_EQ(assumed.axes_origin, "assumed");
  EXPECT_EQ(assumed.model.landmarks, random.landmarks);
  EXPECT_TRUE(assumed.direction_rules_skipped);
  EXPECT_TRUE(assumed.skipped_landmarks.empty());
  // Its frame declared: the Head rules apply (it has a Head part and joint), the others name
  // what the model lacks, one line each.
  ModelPreparationOptions options;
  options.axes = "x-forward,y-up";
  const PreparedModel declared = prepare_model(random, "random", options);
  EXPECT_FALSE(declared.direction_rules_skipped);
  EXPECT_EQ(declared.skipped_landmarks.size(), 13u - 3u - 3u);
  for (const std::string& line : declared.skipped_landmarks) EXPECT_NE(line.find("has no"), std::string::npos);
  for (const char* name : {"nose", "leye", "reye"})
    EXPECT_EQ(declared.landmark_origins.at(name), LandmarkOrigin::Rule) << name;
  for (const auto& [name, vertex] : random.landmarks) EXPECT_EQ(declared.model.landmarks.at(name), vertex);
}

TEST(LandmarkRules, BadDefinitionsNameTheFileAndTheKey) {
  const testing::ScratchDir dir;
  const std::string path = dir.file("bad.json");
  const auto message = [&](const std::string& text) {
    write_text(path, text);
    try {
      read_landmark_rules(path);
    } catch (const Error& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"landmarks": {"a": {"parts": ["Head"]}}})").find("key 'landmarks.a'"), std::string::npos);
  EXPECT_NE(message(R"({"landmarks": {"a": {"extreme": {"up": 0}}}})").find("non-zero"), std::string::npos);
  EXPECT_NE(message(R"({"landmarks": {"a": {"extreme": {"down": 1}}}})").find("landmarks.a.extreme.down"),
            std::string::npos);
  EXPECT_NE(message(R"({"landmarks": {"a": {"near": {"joints": {"Head": 0.5}}}}})").find("summing to 1"),
            std::string::npos);
  EXPECT_NE(message(R"({"landmark": {}})").find(path), std::string::npos);
  // A vertex outside the model is an error of the rule, naming the definitions file.
  const BodyModel& horse = testing::built_default_horse();
  LandmarkRule rule;
  rule.name = "far";
  rule.kind = LandmarkRule::Kind::Vertex;
  rule.vertices["horse-default"] = horse.num_vertices();
  EXPECT_THROW(resolve_landmark_rule(horse, rule, path), Error);
}

}  // namespace
}  // namespace varen::model

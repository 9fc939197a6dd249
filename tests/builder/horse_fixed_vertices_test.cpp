// The fixed-vertex flag: recipe rules select vertices by distance and part; the default recipe
// has none (its muzzle has no mouth interior), so the built model's flag is empty.

#include "varen/tools/builder/horse_fixed_vertices.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "support/default_horse.h"
#include "varen/model/error.h"

namespace {

using varen::model::BodyModel;
using varen::tools::select_fixed_vertices;

class HorseFixedVertices : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = &varen::testing::built_default_horse(); }
  static const BodyModel& horse() { return *model_; }

 private:
  static const BodyModel* model_;
};

const BodyModel* HorseFixedVertices::model_ = nullptr;

nlohmann::json rule_at(const Eigen::Vector3d& near, double radius) {
  return {{"near", {near.x(), near.y(), near.z()}}, {"radius", radius}};
}

TEST_F(HorseFixedVertices, TheDefaultModelHasNoFixedVertices) {
  EXPECT_TRUE(varen::testing::default_horse_recipe().at("fixed_vertices").empty());
  EXPECT_TRUE(horse().fixed_vertices.empty());
}

TEST_F(HorseFixedVertices, RulesSelectTheVerticesWithinTheirRadiusAndPart) {
  const BodyModel& model = horse();
  const int nose = model.landmark_vertex("nose");
  const Eigen::Vector3d tip = model.v_template.row(nose).transpose();
  // A radius below the mesh's edge length picks the vertex itself.
  EXPECT_EQ(select_fixed_vertices(model, nlohmann::json::array({rule_at(tip, 1e-6)})), std::vector<int>{nose});
  // A 6 cm ball: every selected vertex is inside it, every vertex just outside is not.
  const std::vector<int> ball = select_fixed_vertices(model, nlohmann::json::array({rule_at(tip, 0.06)}));
  EXPECT_GT(ball.size(), 10u);
  std::vector<bool> selected(model.num_vertices(), false);
  for (int v : ball) selected[v] = true;
  for (int v = 0; v < model.num_vertices(); ++v) {
    const double distance = (model.v_template.row(v).transpose() - tip).norm();
    if (distance < 0.0599) {
      EXPECT_TRUE(selected[v]) << v;
    }
    if (distance > 0.0601) {
      EXPECT_FALSE(selected[v]) << v;
    }
  }
  EXPECT_TRUE(std::is_sorted(ball.begin(), ball.end()));
  // Two overlapping rules give their union once; a part restricts a rule to that part's vertices.
  EXPECT_EQ(select_fixed_vertices(model, nlohmann::json::array({rule_at(tip, 0.06), rule_at(tip, 0.03)})), ball);
  nlohmann::json in_head = rule_at(tip, 0.06);
  in_head["part"] = "Head";
  const std::vector<int> head = select_fixed_vertices(model, nlohmann::json::array({in_head}));
  const std::vector<int>& head_part = model.parts.at("Head");
  EXPECT_FALSE(head.empty());
  for (int v : head) EXPECT_TRUE(std::find(head_part.begin(), head_part.end(), v) != head_part.end()) << v;
}

TEST_F(HorseFixedVertices, BadRulesNameTheKey) {
  const BodyModel& model = horse();
  auto expect_error = [&](const nlohmann::json& rules, const std::string& key) {
    try {
      select_fixed_vertices(model, rules, "recipe.json");
      ADD_FAILURE() << "expected varen::Error for " << rules.dump();
    } catch (const varen::Error& error) {
      EXPECT_NE(std::string(error.what()).find("recipe.json: key '" + key + "'"), std::string::npos) << error.what();
    }
  };
  expect_error(nlohmann::json::object(), "fixed_vertices");
  expect_error(nlohmann::json::parse(R"([{"near": [0, 1, 0]}])"), "fixed_vertices[0].radius");
  expect_error(nlohmann::json::parse(R"([{"near": [0, 1], "radius": 0.1}])"), "fixed_vertices[0].near");
  expect_error(nlohmann::json::parse(R"([{"near": [0, 1, 0], "radius": -0.1}])"), "fixed_vertices[0].radius");
  expect_error(nlohmann::json::parse(R"([{"near": [0, 1, 0], "radius": 0.1, "part": "Wing"}])"),
               "fixed_vertices[0].part");
  expect_error(nlohmann::json::parse(R"([{"near": [9, 9, 9], "radius": 0.1}])"), "fixed_vertices[0]");
}

}  // namespace

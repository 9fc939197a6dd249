// Vertex error against ground truth with parts left out by name (vertex_error.h), on the capsule
// horse (VAREN joint names, parts keyed by joint name).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/capsule_horse_model.h"
#include "varen/model/error.h"
#include "varen/registration/vertex_error.h"

namespace varen::registration {
namespace {

const model::BodyModel& horse() {
  static const model::BodyModel m = testing::make_capsule_horse_model(8);
  return m;
}

TEST(VertexError, LeavesOutTheShippedPartsAndMeasuresTheRestInMillimetres) {
  const model::BodyModel& m = horse();
  const VertexErrorConfig config = read_vertex_error_config(shipped_vertex_error_config_path(), m);
  ASSERT_FALSE(config.excluded_parts.empty());
  const model::Params params = model::Params::zero(m);
  const Eigen::MatrixX3d posed = model::evaluate(m, params).vertices;
  // Every kept vertex off by 3 mm along y (and one by 7 mm), every excluded vertex by a metre.
  Eigen::MatrixX3d truth = posed;
  truth.col(1).array() += 0.003;
  const std::vector<int> kept = vertices_outside_parts(m, config.excluded_parts);
  std::vector<bool> is_kept(static_cast<size_t>(m.num_vertices()), false);
  for (int v : kept) is_kept[static_cast<size_t>(v)] = true;
  int excluded = 0;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (!is_kept[static_cast<size_t>(v)]) {
      truth(v, 0) += 1.0;
      ++excluded;
    }
  ASSERT_GT(excluded, 0);
  truth(kept.front(), 1) += 0.004;
  const DistanceStats error = vertex_error(m, params, truth, config);
  EXPECT_EQ(error.count, static_cast<int>(kept.size()));
  EXPECT_EQ(error.count + excluded, m.num_vertices());
  EXPECT_NEAR(error.mean, 3.0 + 4.0 / static_cast<double>(kept.size()), 1e-9);
  EXPECT_NEAR(error.median, 3.0, 1e-9);
  EXPECT_NEAR(error.max, 7.0, 1e-9);
  // Without the exclusion the metre-off vertices dominate.
  EXPECT_GT(vertex_error(posed, truth).mean, 100.0);
}

TEST(VertexError, ExcludedPartsAreTheirOwnVerticesOnly) {
  const model::BodyModel& m = horse();
  const std::vector<int> kept = vertices_outside_parts(m, {"Head"});
  EXPECT_EQ(static_cast<int>(kept.size()) + static_cast<int>(m.parts.at("Head").size()), m.num_vertices());
  for (int v : m.parts.at("LEar")) EXPECT_TRUE(std::binary_search(kept.begin(), kept.end(), v));
}

TEST(VertexError, RejectsUnknownPartsMismatchedMeshesAndBadConfigs) {
  const model::BodyModel& m = horse();
  EXPECT_THROW(vertices_outside_parts(m, {"Wing"}), Error);
  const Eigen::MatrixX3d a = Eigen::MatrixX3d::Zero(4, 3), b = Eigen::MatrixX3d::Zero(5, 3);
  EXPECT_THROW(vertex_error(a, b), Error);
  EXPECT_THROW(vertex_error(a, a, {4}), Error);
  const std::string path = (std::filesystem::temp_directory_path() / "varen_vertex_error_test.json").string();
  auto expect_error_naming = [&](const std::string& text, const std::string& needle) {
    std::ofstream(path) << text;
    try {
      read_vertex_error_config(path, m);
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find(needle), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
    }
  };
  expect_error_naming(R"({"excluded_parts": ["LEar", "Wing"]})", "Wing");
  expect_error_naming(R"({"excluded": []})", "excluded");
  expect_error_naming(R"({"excluded_parts": "LEar"})", "excluded_parts");
  expect_error_naming("{", "invalid JSON");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace varen::registration

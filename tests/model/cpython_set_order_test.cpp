// CPython set-order emulation against lists computed by a real CPython (set_order.json, written by
// tests/fixtures/official/make_official_fixtures.py) at VAREN-like sizes.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "varen/model/error.h"
#include "varen/model/io/cpython_set_order.h"
#include "varen/model/io/official_model.h"

namespace varen::model {
namespace {

nlohmann::json set_order_fixture() {
  std::ifstream in(std::string(VAREN_SOURCE_DIR) + "/tests/fixtures/official/set_order.json");
  return nlohmann::json::parse(in);
}

TEST(CPythonSetOrder, MatchesCPythonOnSmallMixedCases) {
  int out_of_order = 0;
  const nlohmann::json fixture = set_order_fixture();
  for (const auto& pair : fixture["pairs"]) {
    const auto a = pair["a"].get<std::vector<std::int64_t>>();
    const auto b = pair["b"].get<std::vector<std::int64_t>>();
    const auto expected = pair["expected"].get<std::vector<std::int64_t>>();
    EXPECT_EQ(cpython_set_intersection_order(a, b), expected) << "|a| = " << a.size() << ", |b| = " << b.size();
    out_of_order += !std::is_sorted(expected.begin(), expected.end());
  }
  EXPECT_GT(out_of_order, 10);  // The fixture really exercises the non-ascending order.
}

TEST(CPythonSetOrder, SetOfSmallIntsIteratesBySlot) {
  // Results of CPython 3.11: 8 takes slot 0 before 1; with 16 in slot 0, key 0 is perturbed to slot 6.
  EXPECT_EQ(cpython_set_order({1, 8}), (std::vector<std::int64_t>{8, 1}));
  EXPECT_EQ(cpython_set_order({16, 1, 0}), (std::vector<std::int64_t>{16, 1, 0}));
  EXPECT_EQ(cpython_set_order({3, 3, 2}), (std::vector<std::int64_t>{2, 3}));
  EXPECT_THROW(cpython_set_order({-1}), Error);
}

TEST(CPythonSetOrder, VarenMuscleVertexListsMatchTheReferenceConstruction) {
  const auto fixture = set_order_fixture();
  const auto part_of_vertex = fixture["part_of_vertex"].get<std::vector<int>>();
  const auto labels = fixture["muscle_labels"].get<std::vector<int>>();
  const std::vector<std::string> joints = {
      "Pelvis", "Spine",  "Spine1", "Spine2", "LScapula", "RScapula", "LFLeg1", "LFLeg2", "LFLeg3", "LFLeg4",
      "LFToe",  "RFLeg1", "RFLeg2", "RFLeg3", "RFLeg4",   "RFToe",    "LBLeg1", "LBLeg2", "LBLeg3", "LBLeg4",
      "LBToe",  "RBLeg1", "RBLeg2", "RBLeg3", "RBLeg4",   "RBToe",    "Neck",   "Neck1",  "Neck2",  "Head",
      "Tail1",  "Tail2",  "Tail3",  "Tail4",  "Tail5",    "Mouth",    "LEar",   "REar"};
  std::map<std::string, std::vector<int>> parts;
  for (std::size_t v = 0; v < part_of_vertex.size(); ++v)
    parts[joints[part_of_vertex[v]]].push_back(static_cast<int>(v));
  EXPECT_EQ(fixture["muscle_parts"].get<std::vector<std::string>>(), varen_muscle_parts());
  const Eigen::VectorXi label_vector =
      Eigen::Map<const Eigen::VectorXi>(labels.data(), static_cast<Eigen::Index>(labels.size()));
  const auto lists = varen_muscle_vertex_lists(parts, label_vector, "set_order.json");
  const auto expected = fixture["vertex_lists"].get<std::vector<std::vector<int>>>();
  ASSERT_EQ(lists.size(), 76u);
  ASSERT_EQ(lists.size(), expected.size());
  std::size_t largest = 0;
  for (std::size_t i = 0; i < lists.size(); ++i) {
    EXPECT_EQ(lists[i], expected[i]) << "muscle " << i;
    largest = std::max(largest, lists[i].size());
  }
  EXPECT_GT(largest, 1100u);
  EXPECT_TRUE(lists[1].empty());
}

}  // namespace
}  // namespace varen::model

// Bone-heat skinning weights on a closed tube: a long bone on the tube's axis and a short one just
// under the top of the skin at its middle, as an ear sits beside the crest of the neck. Without a
// reach the short bone's weight spreads along the skin to vertices the axis bone is as near to;
// with one it moves no skin beyond twice its reach, and the skin it reaches still follows it.

#include "varen/tools/builder/bone_heat_weights.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <vector>

#include "builder/tube_rig.h"

namespace varen::tools {
namespace {

constexpr double kShortBoneReach = 0.1;
constexpr double kSkinAboveShortBone = 0.08;  // Tube radius 0.2, the short bone at height 0.12.

double distance_to_bone(const BoneSegment& bone, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = bone.to - bone.from;
  const double t = std::clamp((p - bone.from).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (bone.from + t * d - p).norm();
}

struct ShortBoneWeights {
  std::vector<double> distance;  // Per vertex, to the short bone (metres).
  std::vector<double> weight;    // Per vertex, the short bone's weight.
};

ShortBoneWeights short_bone_weights(double reach) {
  const model::BodyModel tube = testing::make_tube_rig();  // Along x from 0 to 3, radius 0.2.
  std::vector<BoneSegment> bones = {{{0.0, 0.0, 0.0}, {3.0, 0.0, 0.0}}, {{1.45, 0.12, 0.0}, {1.55, 0.12, 0.0}, reach}};
  const model::SparseRowMatrix weights = bone_heat_weights(tube.v_template, tube.faces, bones);
  ShortBoneWeights out;
  for (Eigen::Index v = 0; v < tube.v_template.rows(); ++v) {
    out.distance.push_back(distance_to_bone(bones[1], tube.v_template.row(v).transpose()));
    out.weight.push_back(weights.coeff(v, 1));
    double sum = 0.0;
    for (model::SparseRowMatrix::InnerIterator it(weights, v); it; ++it) sum += it.value();
    EXPECT_NEAR(sum, 1.0, 1e-12) << "vertex " << v;
  }
  return out;
}

double largest_weight_beyond(const ShortBoneWeights& bone, double distance) {
  double largest = 0.0;
  for (size_t v = 0; v < bone.weight.size(); ++v)
    if (bone.distance[v] > distance) largest = std::max(largest, bone.weight[v]);
  return largest;
}

TEST(BoneHeatWeights, AShortBoneWithoutReachMovesSkinFarFromIt) {
  const ShortBoneWeights unlimited = short_bone_weights(std::numeric_limits<double>::infinity());
  EXPECT_GT(largest_weight_beyond(unlimited, 2.0 * kShortBoneReach), 0.2);
}

TEST(BoneHeatWeights, ABoneMovesNoSkinBeyondTwiceItsReach) {
  const ShortBoneWeights reached = short_bone_weights(kShortBoneReach);
  EXPECT_EQ(largest_weight_beyond(reached, 2.0 * kShortBoneReach), 0.0);
  // The skin right above the short bone still moves with it.
  int near_vertices = 0;
  for (size_t v = 0; v < reached.weight.size(); ++v) {
    if (reached.distance[v] > kSkinAboveShortBone + 0.01) continue;
    ++near_vertices;
    EXPECT_GT(reached.weight[v], 0.4) << "vertex " << v;
  }
  EXPECT_GT(near_vertices, 0);
}

}  // namespace
}  // namespace varen::tools

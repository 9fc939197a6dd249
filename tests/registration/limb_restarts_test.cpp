// The measures of the limb restarts (limb_restarts.h) on the capsule horse: which vertices a limb
// holds, how far they lie from a scan, and the truncated Chamfer distance that compares fits.

#include <gtest/gtest.h>

#include "support/capsule_horse_model.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/registration/limb_restarts.h"

namespace varen::registration {
namespace {

const model::BodyModel& capsule_horse() {
  static const model::BodyModel m = testing::make_capsule_horse_model(8);
  return m;
}

Eigen::MatrixX3d rest_mesh() {
  const model::BodyModel& m = capsule_horse();
  return model::evaluate(m, model::Params::zero(m)).vertices;
}

TEST(LimbRestarts, ALimbHoldsTheVerticesSkinnedMostToItsJointsAndNoOthers) {
  const model::BodyModel& m = capsule_horse();
  const int top = m.joint_index("LFLeg1");
  const std::vector<int> limb = limb_vertices(m, top);
  std::vector<bool> in_limb(static_cast<size_t>(m.num_vertices()), false);
  for (int v : limb) in_limb[static_cast<size_t>(v)] = true;
  const Eigen::MatrixXd weights(m.lbs_weights);
  int toe = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    Eigen::Index strongest = 0;
    weights.row(v).maxCoeff(&strongest);
    int j = static_cast<int>(strongest);
    while (j > top) j = m.parents[static_cast<size_t>(j)];
    EXPECT_EQ(in_limb[static_cast<size_t>(v)], j == top) << "vertex " << v;
    toe += static_cast<int>(strongest) == m.joint_index("LFToe");
  }
  EXPECT_GT(toe, 0);
  EXPECT_GT(limb.size(), 0u);
  EXPECT_LT(limb.size(), static_cast<size_t>(m.num_vertices()) / 4);
  EXPECT_THROW(limb_vertices(m, m.num_joints()), Error);
}

TEST(LimbRestarts, MeasuresDistancesToTheScanInMetres) {
  const model::BodyModel& m = capsule_horse();
  const Eigen::MatrixX3d mesh = rest_mesh();
  // The scan is the mesh's vertices 3 mm higher: every vertex has its own point 3 mm off, and
  // where the capsules' vertices crowd (their poles) another one a little nearer.
  Eigen::MatrixX3d points = mesh;
  points.col(1).array() += 0.003;
  const ScanIndex shifted(points, Eigen::MatrixX3d());
  const double leg = mean_distance_to_scan(mesh, limb_vertices(m, m.joint_index("RBLeg1")), shifted);
  EXPECT_LE(leg, 0.003 + 1e-12);
  EXPECT_GT(leg, 0.0029);
  EXPECT_EQ(mean_distance_to_scan(mesh, {}, shifted), 0.0);
  const double both = truncated_chamfer(mesh, shifted, 0.05);
  EXPECT_LE(both, 0.006 + 1e-12);
  EXPECT_GT(both, 0.0059);
  EXPECT_NEAR(truncated_chamfer(mesh, shifted, 0.001), 0.002, 1e-6);  // Each side capped.
  const ScanIndex exact(mesh, Eigen::MatrixX3d());
  EXPECT_NEAR(truncated_chamfer(mesh, exact, 0.05), 0.0, 1e-12);
  // One scan point a metre away counts the cap, once among the scan's points.
  Eigen::MatrixX3d with_leftover(mesh.rows() + 1, 3);
  with_leftover << mesh, Eigen::RowVector3d(0.0, 5.0, 0.0);
  const ScanIndex leftover(with_leftover, Eigen::MatrixX3d());
  EXPECT_NEAR(truncated_chamfer(mesh, leftover, 0.05), 0.05 / static_cast<double>(with_leftover.rows()), 1e-12);
}

TEST(LimbRestarts, StridedPointsKeepEveryKthRowUpToTheCount) {
  Eigen::MatrixX3d points(10, 3);
  for (int r = 0; r < 10; ++r) points.row(r) = Eigen::RowVector3d(r, 0, 0);
  const Eigen::MatrixX3d four = strided_points(points, 4);
  ASSERT_EQ(four.rows(), 4);
  EXPECT_EQ(four.col(0).transpose(), Eigen::RowVector4d(0, 3, 6, 9));
  EXPECT_EQ(strided_points(points, 5).rows(), 5);
  EXPECT_EQ(strided_points(points, 0).rows(), 10);
  EXPECT_EQ(strided_points(points, 20).rows(), 10);
}

TEST(LimbRestarts, TheSearchTurnsAFarLimbBackOntoTheScanAndLeavesNearOnesAlone) {
  const model::BodyModel& m = capsule_horse();
  const model::Params truth = model::Params::zero(m);
  const ScanIndex scan(rest_mesh(), Eigen::MatrixX3d());
  LimbRestarts restarts;
  restarts.trigger = 0.02;
  LimbRestart fore;
  fore.joints = {m.joint_index("LFLeg1"), m.joint_index("LFLeg3")};
  fore.angles = {{-0.6, 0.6}, {-0.8, 0.8}};
  LimbRestart hind = fore;
  hind.joints = {m.joint_index("LBLeg1"), m.joint_index("LBLeg3")};
  restarts.limbs = {fore, hind};
  // The fit left the foreleg turned at the top and folded below; the previous frame had it
  // turned only at the top.
  model::Params landed = truth;
  landed.body_pose(m.joint_index("LFLeg1") - 1, 2) = 0.6;
  landed.body_pose(m.joint_index("LFLeg3") - 1, 2) = -0.8;
  Eigen::MatrixX3d previous = truth.body_pose;
  previous(m.joint_index("LFLeg1") - 1, 2) = 0.6;
  const LimbSearch search = search_limb_starts(m, landed, previous, scan, scan, restarts);
  EXPECT_EQ(search.limbs, std::vector<std::string>{"LFLeg1"});
  EXPECT_GT(search.landed_score, 0.01);
  EXPECT_NEAR(search.start_score, 0.0, 1e-9);
  EXPECT_TRUE(search.start.body_pose.isApprox(truth.body_pose)) << search.start.body_pose;
  // A fit whose limbs all lie on the scan is left as it is.
  const LimbSearch none = search_limb_starts(m, truth, previous, scan, scan, restarts);
  EXPECT_TRUE(none.limbs.empty());
  EXPECT_EQ(none.start_score, none.landed_score);
}

}  // namespace
}  // namespace varen::registration

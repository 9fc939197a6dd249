#include "varen/tools/builder/bone_scaling.h"

#include <gtest/gtest.h>

#include "builder/tube_rig.h"
#include "varen/model/error.h"

namespace {

// Tube along x: Root at 0, A at 1, B at 2, end at 3; radius 0.2; weights blend over +-0.2.
TEST(BoneScaling, FramesFollowTheBonesWithWidthAlongTheLateralAxis) {
  const varen::model::BodyModel rig = varen::testing::make_tube_rig();
  const auto frames = varen::tools::bone_frames(rig, rig.J_regressor * rig.v_template);
  for (const Eigen::Matrix3d& frame : frames) {
    EXPECT_LT((frame.col(0) - Eigen::Vector3d::UnitX()).norm(), 1e-9);  // B, a leaf: towards its part's centroid
    EXPECT_LT((frame.col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
    EXPECT_LT((frame.col(1) - Eigen::Vector3d::UnitY()).norm(), 1e-9);
  }
}

TEST(BoneScaling, LengtheningABoneCarriesItsChildrenAndGirthStaysInThePart) {
  const varen::model::BodyModel rig = varen::testing::make_tube_rig();
  Eigen::MatrixX3d scales = Eigen::MatrixX3d::Ones(3, 3);
  scales.row(1) << 1.5, 1.2, 1.2;  // A: half as long again, 20% thicker
  const varen::tools::ScaledBones scaled = varen::tools::scale_bones(rig, scales);
  EXPECT_NEAR(scaled.joints(1, 0), 1.0, 1e-12);
  EXPECT_NEAR(scaled.joints(2, 0), 2.5, 1e-12);  // B rides on the lengthened A
  for (int v = 0; v < rig.num_vertices(); ++v) {
    const Eigen::Vector3d x = rig.v_template.row(v).transpose();
    const Eigen::Vector3d moved = scaled.vertices.row(v).transpose();
    const double radius = std::hypot(x.y(), x.z());
    if (x.x() < 0.8) {  // Root only
      EXPECT_LT((moved - x).norm(), 1e-12) << v;
    } else if (x.x() > 1.2 && x.x() < 1.8) {  // A only: scaled about joint A
      EXPECT_NEAR(moved.x(), 1.0 + 1.5 * (x.x() - 1.0), 1e-12) << v;
      EXPECT_NEAR(std::hypot(moved.y(), moved.z()), 1.2 * radius, 1e-12) << v;
    } else if (x.x() > 2.2) {  // B only: translated by the new joint position
      EXPECT_NEAR(moved.x(), x.x() + 0.5, 1e-12) << v;
      EXPECT_NEAR(std::hypot(moved.y(), moved.z()), radius, 1e-12) << v;
    }
  }
}

TEST(BoneScaling, UnitScalesLeaveTheTemplateAlone) {
  const varen::model::BodyModel rig = varen::testing::make_tube_rig();
  const varen::tools::ScaledBones scaled = varen::tools::scale_bones(rig, Eigen::MatrixX3d::Ones(3, 3));
  EXPECT_LT((scaled.vertices - rig.v_template).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(BoneScaling, RejectsBadScaleFactors) {
  const varen::model::BodyModel rig = varen::testing::make_tube_rig();
  EXPECT_THROW(varen::tools::scale_bones(rig, Eigen::MatrixX3d::Ones(2, 3)), varen::Error);
  Eigen::MatrixX3d scales = Eigen::MatrixX3d::Ones(3, 3);
  scales(1, 1) = 0.0;
  EXPECT_THROW(varen::tools::scale_bones(rig, scales), varen::Error);
}

TEST(BoneScaling, MainChildHeadsTheLargestSubtree) {
  // 0 -> {1, 2}, 2 -> {3}, 3 -> {4, 5}: joint 0's main child is 2, joint 3 has a tie.
  const std::vector<int> main = varen::tools::main_children({-1, 0, 0, 2, 3, 3});
  EXPECT_EQ(main[0], 2);
  EXPECT_EQ(main[1], -1);
  EXPECT_EQ(main[2], 3);
  EXPECT_EQ(main[3], -1);
}

}  // namespace

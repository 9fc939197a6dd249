#include "varen/tools/builder/limb_scaling.h"

#include <gtest/gtest.h>

#include "builder/tube_rig.h"
#include "varen/model/error.h"

namespace {

// A hanging "leg": Root at y = 3, A at y = 2, B at y = 1, foot at y = 0, plus the Root part above.
varen::model::BodyModel hanging_leg() {
  varen::testing::TubeRigSpec spec;
  spec.start = Eigen::Vector3d(0.3, 3.0, -0.2);
  spec.axis = Eigen::Vector3d(0.0, -1.0, 0.0);
  return varen::testing::make_tube_rig(spec);
}

Eigen::MatrixX3d unstack(const Eigen::VectorXd& stacked) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(stacked.data(), stacked.size() / 3,
                                                                                     3);
}

TEST(LimbScaling, VerticalScalingMovesOnlyTheLimbAndKeepsItAttached) {
  const varen::model::BodyModel rig = hanging_leg();
  varen::tools::LimbScaling limb{"leg", {"A", "B"}, 0.1, Eigen::Vector3d(0, 1, 0)};
  const Eigen::MatrixX3d offset = unstack(varen::tools::limb_scaling_direction(rig, limb));
  for (int v = 0; v < rig.num_vertices(); ++v) {
    const Eigen::Vector3d x = rig.v_template.row(v).transpose();
    const Eigen::Vector3d moved = x + offset.row(v).transpose();
    EXPECT_NEAR(offset(v, 0), 0.0, 1e-12);  // vertical axis only
    EXPECT_NEAR(offset(v, 2), 0.0, 1e-12);
    if (x.y() > 2.2) {  // the Root part, not skinned to the limb
      EXPECT_NEAR(offset(v, 1), 0.0, 1e-12) << v;
    } else if (x.y() < 1.8 && x.y() > 1.2) {  // A: scaled about its own, unmoved joint
      EXPECT_NEAR(moved.y(), 2.0 + 1.1 * (x.y() - 2.0), 1e-12) << v;
    } else if (x.y() < 0.8) {  // B: scaled about its joint, which the propagation moved to 0.9
      EXPECT_NEAR(moved.y(), 0.9 + 1.1 * (x.y() - 1.0), 1e-12) << v;
    }
  }
  // The joints regressed from the scaled template: A stays, B shifts by 0.1 * (1 - 2) = -0.1.
  const Eigen::MatrixX3d joints = rig.J_regressor * (rig.v_template + offset);
  const Eigen::MatrixX3d rest = rig.J_regressor * rig.v_template;
  EXPECT_LT((joints.row(0) - rest.row(0)).norm(), 1e-12);
  EXPECT_LT((joints.row(1) - rest.row(1)).norm(), 1e-12);
  EXPECT_NEAR(joints(2, 1) - rest(2, 1), -0.1, 1e-12);
}

TEST(LimbScaling, WholePartScalingOfALeafKeepsItsJoint) {
  const varen::model::BodyModel rig = hanging_leg();
  varen::tools::LimbScaling ears{"ears", {"B"}, 0.05, Eigen::Vector3d::Ones()};
  const Eigen::MatrixX3d offset = unstack(varen::tools::limb_scaling_direction(rig, ears));
  const Eigen::Vector3d joint_b(0.3, 1.0, -0.2);
  for (int v = 0; v < rig.num_vertices(); ++v) {
    const Eigen::Vector3d x = rig.v_template.row(v).transpose();
    if (x.y() < 0.8) {
      EXPECT_LT((x + offset.row(v).transpose() - (joint_b + 1.05 * (x - joint_b))).norm(), 1e-12) << v;
    } else if (x.y() > 1.2) {
      EXPECT_LT(offset.row(v).norm(), 1e-12) << v;
    }
  }
}

TEST(LimbScaling, ScalingAMiddlePartTranslatesThePartsBelowIt) {
  const varen::model::BodyModel rig = hanging_leg();
  varen::tools::LimbScaling limb{"upper", {"A"}, 0.1, Eigen::Vector3d(0, 1, 0)};
  const Eigen::MatrixX3d offset = unstack(varen::tools::limb_scaling_direction(rig, limb));
  for (int v = 0; v < rig.num_vertices(); ++v) {
    if (rig.v_template(v, 1) < 0.8) {
      EXPECT_NEAR(offset(v, 1), -0.1, 1e-12) << v;  // B rides along rigidly
    }
  }
}

TEST(LimbScaling, UnknownJointIsAnErrorNamingTheLimb) {
  const varen::model::BodyModel rig = hanging_leg();
  try {
    varen::tools::limb_scaling_direction(rig, {"tail", {"Tail9"}, 0.1, Eigen::Vector3d(0, 1, 0)});
    FAIL() << "expected varen::Error";
  } catch (const varen::Error& error) {
    EXPECT_NE(std::string(error.what()).find("tail"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("Tail9"), std::string::npos);
  }
}

}  // namespace

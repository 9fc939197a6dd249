// Which part drives each muscle: hand-made deformers whose answer is known, and the labels of a
// random model's muscles at poses that move one joint.

#include <gtest/gtest.h>

#include <cmath>

#include "random_deformer.h"
#include "support/test_models.h"
#include "varen/learning/deformation_features.h"
#include "varen/learning/muscle_drivers.h"
#include "varen/model/error.h"

namespace varen::learning {
namespace {

// Three joints (P = 4 * 2 + 2 = 10 features), one vertex per muscle; muscle i's decoder is
// `columns` (a 3 x 10 block), A all ones, W_m all ones.
model::MuscleDeformer one_vertex_deformer(const std::vector<Eigen::MatrixXd>& columns) {
  model::MuscleDeformer deformer;
  const int M = static_cast<int>(columns.size());
  deformer.A = Eigen::MatrixXd::Ones(M, 10);
  deformer.W_m = Eigen::MatrixXd::Ones(M, 10);
  for (int i = 0; i < M; ++i) {
    deformer.vertex_lists.push_back({i});
    deformer.decoders.push_back(columns[i]);
  }
  return deformer;
}

// The features of a three-joint pose turning joint 1 by `first` and joint 2 by `second` radians about z.
Eigen::VectorXd features_at(double first, double second) {
  model::Params params;
  params.body_pose = Eigen::MatrixX3d::Zero(2, 3);
  params.body_pose(0, 2) = first;
  params.body_pose(1, 2) = second;
  params.betas = Eigen::VectorXd::Constant(2, 1.5);
  return muscle_features(params, 3);
}

TEST(MuscleDrivers, TheJointWhoseRotationMovesTheMuscleMostDrivesIt) {
  Eigen::MatrixXd on_first = Eigen::MatrixXd::Zero(3, 10), on_both = Eigen::MatrixXd::Zero(3, 10);
  on_first(0, 3) = 1.0;  // joint 1's z
  on_both(0, 3) = 1.0;
  on_both(1, 7) = 3.0;  // joint 2's z, three times as strong
  const model::MuscleDeformer deformer = one_vertex_deformer({on_first, on_both});
  const Eigen::VectorXi drivers = muscle_driving_joints(deformer, features_at(0.4, 0.4));
  EXPECT_EQ(drivers(0), 1);
  EXPECT_EQ(drivers(1), 2);
  // Joint 2 at rest moves nothing, so joint 1 drives both.
  const Eigen::VectorXi first_only = muscle_driving_joints(deformer, features_at(0.4, 0.0));
  EXPECT_EQ(first_only(0), 1);
  EXPECT_EQ(first_only(1), 1);
  // At the rest pose no joint moves any muscle; the betas' columns never count.
  Eigen::MatrixXd betas_only = Eigen::MatrixXd::Zero(3, 10);
  betas_only(2, 8) = 5.0;
  const Eigen::VectorXi rest = muscle_driving_joints(one_vertex_deformer({on_both, betas_only}), features_at(0, 0));
  EXPECT_EQ(rest(0), -1);
  EXPECT_EQ(rest(1), -1);
}

TEST(MuscleDrivers, AConstantWeightOnAQuaternionsRealPartDoesNotDriveTheMuscle) {
  // A large decoder column on joint 1's w and a small one on joint 2's z. Joint 1 barely turns,
  // so its w stays near 1: through the decoder its block gives the largest offset at this pose,
  // but nearly all of it is there at the rest pose too. What moves the muscle is joint 2.
  Eigen::MatrixXd decoder = Eigen::MatrixXd::Zero(3, 10);
  decoder(0, 0) = 10.0;
  decoder(0, 7) = 0.1;
  const Eigen::VectorXd b = features_at(2.0 * std::acos(1.0 - 1e-6), 0.5);
  ASSERT_GT((decoder.middleCols<4>(0) * b.segment<4>(0)).norm(), (decoder.middleCols<4>(4) * b.segment<4>(4)).norm());
  EXPECT_EQ(muscle_driving_joints(one_vertex_deformer({decoder}), b)(0), 2);
}

TEST(MuscleDrivers, FeaturesOfAnotherSizeAreRefused) {
  const model::MuscleDeformer deformer = one_vertex_deformer({Eigen::MatrixXd::Zero(3, 10)});
  EXPECT_THROW(muscle_driving_joints(deformer, Eigen::VectorXd::Zero(14)), Error);
}

TEST(MuscleDrivers, EveryMovedVertexOfARandomDeformerIsLabelledWithTheOnlyTurnedJoint) {
  model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  model.muscles = random_selected_deformer(model, 4);
  model::Params params = model::Params::zero(model);
  EXPECT_TRUE((muscle_driver_labels(model, params).array() == -1).all());
  for (int joint = 1; joint < model.num_joints(); ++joint) {
    params.body_pose.setZero();
    params.body_pose(joint - 1, 0) = 0.3;
    const Eigen::VectorXi labels = muscle_driver_labels(model, params);
    int moved = 0;
    for (int v = 0; v < labels.size(); ++v) {
      if (labels(v) < 0) continue;
      EXPECT_EQ(labels(v), joint) << "vertex " << v;
      ++moved;
    }
    // The muscles whose selection includes the joint move: at least one vertex each.
    int selecting = 0;
    for (int i = 0; i < model.muscles->num_muscles(); ++i)
      if (model.muscles->A.row(i).segment<4>(4 * (joint - 1)).sum() > 0 && !model.muscles->vertex_lists[i].empty())
        ++selecting;
    EXPECT_EQ(moved > 0, selecting > 0) << "joint " << joint;
  }
  model.muscles.reset();
  EXPECT_THROW(muscle_driver_labels(model, params), Error);
}

TEST(MuscleDrivers, PartsNamedAfterJointsOverrideTheLargestSkinningWeight) {
  model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  model.parts.clear();
  const Eigen::VectorXi by_weight = vertex_part_joints(model);
  for (int v = 0; v < model.num_vertices(); ++v) {
    Eigen::Index largest = 0;
    Eigen::RowVectorXd(model.lbs_weights.row(v)).maxCoeff(&largest);
    EXPECT_EQ(by_weight(v), largest) << "vertex " << v;
  }
  const int joint = model.num_joints() - 1;
  model.parts[model.joint_names[joint]] = {0, 1, 2};
  model.parts["not_a_joint"] = {3};
  const Eigen::VectorXi labels = vertex_part_joints(model);
  for (int v : {0, 1, 2}) EXPECT_EQ(labels(v), joint);
  EXPECT_EQ(labels(3), by_weight(3));
}

}  // namespace
}  // namespace varen::learning

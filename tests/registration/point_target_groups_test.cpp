// The block-sparse data terms: model::vertex_joint_dependencies lists exactly the joints that
// move each vertex, and the ModelPointCosts of group_point_targets, each over its own few blocks,
// give the same residuals, normal equations and gradient as one cost over every block.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "model_point_cost.h"
#include "support/test_models.h"
#include "varen/model/joint_dependencies.h"
#include "varen/registration/parameter_blocks.h"

namespace varen::registration {
namespace {

// Rotating a joint the vertex does not depend on must leave it bit for bit; rotating one it
// depends on by 0.3 rad moves it (on this random model, by far more than round-off).
void expect_dependencies_exact(const model::BodyModel& model, model::PoseCorrectives correctives) {
  const std::vector<std::vector<int>> dependencies = model::vertex_joint_dependencies(model, correctives);
  ASSERT_EQ(dependencies.size(), static_cast<size_t>(model.num_vertices()));
  model::EvaluateOptions options;
  options.correctives = correctives;
  const model::Params params = testing::make_random_params(model, 5, 0.5, 1.0);
  const Eigen::MatrixX3d base = model::evaluate(model, params, options).vertices;
  int listed = 0, unlisted = 0;
  for (int k = 0; k < model.num_joints(); ++k) {
    model::Params moved = params;
    if (k == 0)
      moved.global_orient += Eigen::Vector3d(0.3, -0.2, 0.1);
    else
      moved.body_pose.row(k - 1) += Eigen::RowVector3d(0.3, -0.2, 0.1);
    const Eigen::MatrixX3d vertices = model::evaluate(model, moved, options).vertices;
    for (int v = 0; v < model.num_vertices(); ++v) {
      const std::vector<int>& joints = dependencies[static_cast<size_t>(v)];
      const bool depends = std::binary_search(joints.begin(), joints.end(), k);
      const double moved_by = (vertices.row(v) - base.row(v)).norm();
      if (depends) {
        ++listed;
        EXPECT_GT(moved_by, 1e-6) << "vertex " << v << " joint " << k;
      } else {
        ++unlisted;
        EXPECT_EQ(moved_by, 0.0) << "vertex " << v << " joint " << k;
      }
    }
  }
  EXPECT_GT(unlisted, 0);  // There must be zeros to check,
  EXPECT_GT(listed, 0);    // and dependencies.
}

TEST(VertexJointDependencies, ListsExactlyTheJointsThatMoveEachVertex) {
  const model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  expect_dependencies_exact(model, model::PoseCorrectives::None);
  expect_dependencies_exact(model, model::PoseCorrectives::Muscles);
}

TEST(VertexJointDependencies, PoseBlendShapesAddTheJointsTheirRowsRead) {
  model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  // Random posedirs read every joint everywhere; clear joint 3's columns on the first half of the
  // vertices so that only the other half depends on it through the blend shapes.
  for (int v = 0; v < model.num_vertices() / 2; ++v) model.posedirs.block(3 * v, 9 * 2, 3, 9).setZero();
  expect_dependencies_exact(model, model::PoseCorrectives::PoseBlendShapes);
  const auto dependencies = model::vertex_joint_dependencies(model, model::PoseCorrectives::PoseBlendShapes);
  const auto& last = dependencies.back();
  EXPECT_TRUE(std::binary_search(last.begin(), last.end(), 3));
}

std::vector<PointTarget> mixed_targets(const model::BodyModel& model, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vertex(0, model.num_vertices() - 1);
  std::uniform_real_distribution<double> unit(0.05, 1.0), coordinate(-0.5, 0.5);
  std::vector<PointTarget> targets;
  for (int t = 0; t < count; ++t) {
    PointTarget target = PointTarget::vertex(
        vertex(rng), Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng)), 3.0 * unit(rng));
    if (t % 3 != 0) {  // Two in three on a face; every other target point-to-plane.
      target.corners = Eigen::Vector3i(target.corners[0], vertex(rng), vertex(rng));
      target.barycentric = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      target.barycentric /= target.barycentric.sum();
    }
    if (t % 2 == 0) target.normal = Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng)).normalized();
    targets.push_back(target);
  }
  return targets;
}

// Residuals, J^T J and J^T r of `cost` over the full parameter vector (ParameterBlocks' order,
// blocks laid end to end), from the parameter values `blocks`.
struct NormalEquations {
  double squared_norm = 0.0;
  Eigen::MatrixXd JtJ;
  Eigen::VectorXd Jtr;
};

void accumulate(const ModelPointCost& cost, const ParameterBlocks& blocks, NormalEquations& out) {
  const std::vector<int> sizes = blocks.block_sizes();
  std::vector<int> offset(sizes.size() + 1, 0);
  for (size_t b = 0; b < sizes.size(); ++b) offset[b + 1] = offset[b] + sizes[b];
  if (out.JtJ.size() == 0) {
    out.JtJ = Eigen::MatrixXd::Zero(offset.back(), offset.back());
    out.Jtr = Eigen::VectorXd::Zero(offset.back());
  }
  const int rows = cost.num_residuals();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, offset.back());
  std::vector<model::RowMatrixXd> jacobians;
  std::vector<double*> jacobian_pointers;
  std::vector<const double*> parameters;
  for (int b : cost.blocks()) {
    jacobians.emplace_back(rows, sizes[static_cast<size_t>(b)]);
    parameters.push_back(blocks.blocks()[static_cast<size_t>(b)]);
  }
  for (model::RowMatrixXd& j : jacobians) jacobian_pointers.push_back(j.data());
  Eigen::VectorXd residuals(rows);
  ASSERT_TRUE(cost.Evaluate(parameters.data(), residuals.data(), jacobian_pointers.data()));
  for (size_t i = 0; i < cost.blocks().size(); ++i)
    J.middleCols(offset[static_cast<size_t>(cost.blocks()[i])], jacobians[i].cols()) = jacobians[i];
  out.squared_norm += residuals.squaredNorm();
  out.JtJ += J.transpose() * J;
  out.Jtr += J.transpose() * residuals;
}

TEST(GroupPointTargets, GroupedCostsGiveTheSameNormalEquationsAsOneCost) {
  const model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  const model::Params params = testing::make_random_params(model, 9, 0.5, 1.0);
  const ParameterBlocks blocks(model, params);
  const std::vector<PointTarget> targets = mixed_targets(model, 120, 3);
  const model::EvaluateOptions options;  // Auto: the muscles.

  NormalEquations single, grouped;
  accumulate(ModelPointCost(model, targets, options), blocks, single);

  const auto dependencies = model::vertex_joint_dependencies(model, options.correctives);
  const std::vector<PointTargetGroup> groups = group_point_targets(model, dependencies, targets, 7);
  size_t total = 0, fewer_blocks = 0;
  const size_t all_blocks = blocks.block_sizes().size();
  for (const PointTargetGroup& group : groups) {
    EXPECT_LE(group.targets.size(), 7u);
    EXPECT_TRUE(std::is_sorted(group.blocks.begin(), group.blocks.end()));
    EXPECT_EQ(group.blocks.front(), 0);
    EXPECT_EQ(group.blocks.back(), static_cast<int>(all_blocks) - 1);  // The betas.
    total += group.targets.size();
    fewer_blocks += group.blocks.size() < all_blocks;
    // Held values far from the solve's: the targets must not see them.
    model::Params held = testing::make_random_params(model, 77, 1.0, 1.0);
    accumulate(ModelPointCost(model, group.targets, options, group.blocks, held), blocks, grouped);
  }
  EXPECT_EQ(total, targets.size());
  EXPECT_GT(fewer_blocks, 0u);  // Some group must leave joints out, or nothing is tested.

  // Sums of the same products in another order: round-off of ~1e-15 relative.
  EXPECT_NEAR(grouped.squared_norm, single.squared_norm, 1e-12 * single.squared_norm);
  EXPECT_LT((grouped.JtJ - single.JtJ).norm(), 1e-12 * single.JtJ.norm());
  EXPECT_LT((grouped.Jtr - single.Jtr).norm(), 1e-12 * single.Jtr.norm());
}

TEST(ModelPointCost, PointToPlaneIsOneResidualAlongTheNormal) {
  const model::BodyModel model = testing::make_random_model(testing::RandomModelSpec::small());
  const model::Params params = testing::make_random_params(model, 2, 0.5, 1.0);
  const ParameterBlocks blocks(model, params);
  PointTarget target = PointTarget::vertex(11, Eigen::Vector3d(0.1, 0.2, 0.3), 2.5);
  target.normal = Eigen::Vector3d(1.0, 2.0, -2.0) / 3.0;
  const ModelPointCost cost(model, {target}, {});
  ASSERT_EQ(cost.num_residuals(), 1);
  double residual = 0.0;
  ASSERT_TRUE(cost.Evaluate(blocks.blocks().data(), &residual, nullptr));
  const Eigen::Vector3d vertex = model::evaluate(model, params).vertices.row(11).transpose();
  EXPECT_NEAR(residual, 2.5 * target.normal->dot(vertex - target.target), 1e-12);
}

}  // namespace
}  // namespace varen::registration

#include "varen/model/shaped_rest.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "support/test_models.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"

namespace varen::model {
namespace {

using testing::make_random_model;
using testing::make_random_params;
using testing::RandomModelSpec;

// A small random model with muscles and a personal shape, so every term of the rest shape counts.
BodyModel model_with_personal_shape() {
  BodyModel model = make_random_model(RandomModelSpec::small());
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> offset(-0.01, 0.01);
  model.personal_shape.resize(model.num_vertices(), 3);
  for (Eigen::Index v = 0; v < model.personal_shape.rows(); ++v)
    for (int c = 0; c < 3; ++c) model.personal_shape(v, c) = offset(rng);
  return model;
}

TEST(ShapedRest, HoldsTheShapedTemplateAndTheRestJointsOfEvaluate) {
  const BodyModel model = model_with_personal_shape();
  Params params = make_random_params(model, 42);
  params.betas.conservativeResize(2);  // Fewer betas than the model: the rest are zero.
  const ShapedRest shaped = shaped_rest(model, params.betas);
  ASSERT_EQ(shaped.betas.size(), model.num_betas());
  EXPECT_EQ(shaped.betas.tail(model.num_betas() - 2).cwiseAbs().maxCoeff(), 0.0);

  Eigen::VectorXd betas = Eigen::VectorXd::Zero(model.num_betas());
  betas.head(2) = params.betas;
  for (int v : {0, 57, model.num_vertices() - 1}) {
    const Eigen::Vector3d expected = model.v_template.row(v).transpose() +
                                     model.shapedirs.middleRows<3>(3 * v) * betas +
                                     model.personal_shape.row(v).transpose();
    EXPECT_LT((shaped.vertices.row(v).transpose() - expected).norm(), 1e-14) << "vertex " << v;
  }
  // The joints come from the shaped vertices, personal shape included, as evaluate() regresses them.
  EXPECT_EQ(shaped.joints, evaluate(model, params).rest_joints);
  EXPECT_LT((shaped.joints - model.J_regressor * shaped.vertices).norm(), 1e-12);
}

TEST(ShapedRest, EvaluationsWithItMatchThoseWithout) {
  const BodyModel model = model_with_personal_shape();
  const Params params = make_random_params(model, 43);
  const ShapedRest shaped = shaped_rest(model, params.betas);
  for (PoseCorrectives correctives :
       {PoseCorrectives::None, PoseCorrectives::Muscles, PoseCorrectives::PoseBlendShapes}) {
    EvaluateOptions plain;
    plain.correctives = correctives;
    plain.vertex_subset = {150, 3, 77, 3, 199, 0};
    EvaluateOptions cached = plain;
    cached.shaped_rest = &shaped;

    const ModelOutput a = evaluate(model, params, plain), b = evaluate(model, params, cached);
    EXPECT_LT((a.vertices - b.vertices).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(a.joints, b.joints);

    ModelJacobian ja, jb;
    const ModelOutput c = evaluate_with_jacobian(model, params, plain, ja);
    const ModelOutput d = evaluate_with_jacobian(model, params, cached, jb);
    EXPECT_LT((c.vertices - d.vertices).cwiseAbs().maxCoeff(), 1e-14);
    ASSERT_EQ(ja.vertices.cols(), jb.vertices.cols());
    EXPECT_LT((ja.vertices - jb.vertices).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(ja.joints, jb.joints);
  }
}

TEST(ShapedRest, EvaluationPosesTheGivenRestShape) {
  const BodyModel model = model_with_personal_shape();
  Params params = Params::zero(model);
  params.betas = make_random_params(model, 47).betas;
  ShapedRest shaped = shaped_rest(model, params.betas);
  const Eigen::RowVector3d shift(0.1, -0.02, 0.03);
  shaped.vertices.rowwise() += shift;
  EvaluateOptions plain;
  plain.correctives = PoseCorrectives::None;
  EvaluateOptions cached = plain;
  cached.shaped_rest = &shaped;
  // At zero pose skinning is the identity, so the shifted rest shape comes out shifted.
  const Eigen::MatrixX3d expected = evaluate(model, params, plain).vertices.rowwise() + shift;
  EXPECT_LT((evaluate(model, params, cached).vertices - expected).cwiseAbs().maxCoeff(), 1e-14);
  ModelJacobian jacobian;
  EXPECT_LT((evaluate_with_jacobian(model, params, cached, jacobian).vertices - expected).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(ShapedRest, ParamsWithOtherBetasOrAnotherModelThrow) {
  const BodyModel model = model_with_personal_shape();
  Params params = make_random_params(model, 44);
  const ShapedRest shaped = shaped_rest(model, params.betas);
  EvaluateOptions options;
  options.shaped_rest = &shaped;
  params.betas[1] += 1e-9;
  ModelJacobian jacobian;
  try {
    evaluate(model, params, options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("other betas"), std::string::npos) << e.what();
  }
  EXPECT_THROW(evaluate_with_jacobian(model, params, options, jacobian), Error);

  RandomModelSpec spec = RandomModelSpec::small();
  spec.num_vertices = 150;
  const BodyModel other = make_random_model(spec);
  try {
    evaluate(other, make_random_params(other, 45), options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("shaped_rest has " + std::to_string(model.num_vertices()) + " vertices"),
              std::string::npos)
        << e.what();
  }
}

TEST(ShapedRest, TooManyOrNonFiniteBetasThrow) {
  const BodyModel model = model_with_personal_shape();
  EXPECT_THROW(shaped_rest(model, Eigen::VectorXd::Zero(model.num_betas() + 1)), Error);
  Eigen::VectorXd betas = Eigen::VectorXd::Zero(model.num_betas());
  betas[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(shaped_rest(model, betas), Error);
}

TEST(JacobianWithoutBetas, KeepsEveryPoseAndTranslColumnAndDropsTheBetas) {
  const BodyModel model = model_with_personal_shape();
  const Params params = make_random_params(model, 46);
  for (PoseCorrectives correctives :
       {PoseCorrectives::None, PoseCorrectives::Muscles, PoseCorrectives::PoseBlendShapes}) {
    EvaluateOptions full;
    full.correctives = correctives;
    EvaluateOptions without = full;
    without.betas_jacobian = false;
    ModelJacobian a, b;
    const ModelOutput out_a = evaluate_with_jacobian(model, params, full, a);
    const ModelOutput out_b = evaluate_with_jacobian(model, params, without, b);
    EXPECT_EQ(out_a.vertices, out_b.vertices);
    EXPECT_EQ(b.layout.num_betas, 0);
    EXPECT_EQ(b.layout.num_joints, model.num_joints());
    const int pose_columns = 3 * model.num_joints() + 3;
    ASSERT_EQ(b.vertices.cols(), pose_columns);
    ASSERT_EQ(b.joints.cols(), pose_columns);
    EXPECT_EQ(RowMatrixXd(a.vertices.leftCols(pose_columns)), b.vertices);
    EXPECT_EQ(RowMatrixXd(a.joints.leftCols(pose_columns)), b.joints);
  }
}

}  // namespace
}  // namespace varen::model

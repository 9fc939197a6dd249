// Learning from output trees of `varen register` built from known model instances: the rest-pose
// shapes and offsets are carried back exactly, the learned shape space and deformer reproduce
// them, and bad trees fail with one line naming the folder or file.

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "support/batch_out_tree.h"
#include "random_deformer.h"
#include "support/test_models.h"
#include "varen/learning/deformation_learning.h"
#include "varen/learning/muscle_learning.h"
#include "varen/learning/shape_learning.h"
#include "varen/learning/training_set.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/params_io.h"
#include "varen/model/io/personal_shape_io.h"
#include "varen/model/personal_shape.h"
#include "varen/tools/batch/run_outputs.h"

namespace varen::learning {
namespace {

using testing::BatchOutTree;
using testing::make_random_model;
using testing::make_random_params;
using testing::RandomModelSpec;

Eigen::MatrixX3d random_offsets(int rows, double scale, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-scale, scale);
  Eigen::MatrixX3d offsets(rows, 3);
  for (Eigen::Index i = 0; i < offsets.size(); ++i) offsets.data()[i] = uniform(random);
  return offsets;
}

// Writes one registered scan: `posed` as refined.ply, `params` as params.json.
void write_registration(const BatchOutTree& tree, const model::BodyModel& body, const std::string& horse,
                        const std::string& sequence, const std::string& frame, const model::Params& params,
                        const Eigen::MatrixX3d& posed) {
  model::TriangleMesh mesh;
  mesh.vertices = posed;
  mesh.faces = body.faces;
  const std::string dir =
      tree.write_frame(horse, sequence, frame, mesh, posed.topRows(10), "ok", "", {}, "refined.ply");
  model::write_params(dir + "/params.json", params, body);
}

model::Params small_pose(const model::BodyModel& body, std::uint32_t seed, double pose_scale) {
  model::Params params = make_random_params(body, seed, pose_scale, 1.0);
  params.global_orient.setZero();
  return params;
}

TEST(TrainingSet, CarriesPrototypesBackToTheirRestShapes) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  BatchOutTree tree;
  std::vector<Eigen::MatrixX3d> truth;
  for (int h = 0; h < 3; ++h) {
    const model::Params params = small_pose(body, 10 + h, 0.2);
    const Eigen::MatrixX3d personal = random_offsets(body.num_vertices(), 0.004, 20 + h);
    const Eigen::MatrixX3d posed = model::evaluate(model::with_personal_shape(body, personal), params).vertices;
    write_registration(tree, body, "horse_" + std::to_string(h), "", "prototype", params, posed);
    Eigen::VectorXd betas = Eigen::VectorXd::Zero(body.num_betas());
    betas.head(params.betas.size()) = params.betas;
    const Eigen::VectorXd shaped = body.shapedirs * betas;
    Eigen::MatrixX3d rest = body.v_template + personal;
    for (int v = 0; v < body.num_vertices(); ++v) rest.row(v) += shaped.segment<3>(3 * v).transpose();
    truth.push_back(rest);
  }
  HoldoutOptions holdout;
  holdout.horses = {"horse_1"};
  const std::vector<RestPrototype> prototypes =
      read_rest_prototypes(tools::read_batch_outputs(tree.root().string()), body, holdout);
  ASSERT_EQ(prototypes.size(), 2u);
  EXPECT_EQ(prototypes[0].horse, "horse_0");
  EXPECT_EQ(prototypes[1].horse, "horse_2");
  // The PLY holds float32 coordinates: about 1e-7 m at this scale.
  EXPECT_LT((prototypes[0].vertices - truth[0]).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((prototypes[1].vertices - truth[2]).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(TrainingSet, RunWithoutPrototypesFailsNamingTheFolder) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  BatchOutTree tree;
  write_registration(tree, body, "horse_0", "walk", "frame_000000", small_pose(body, 1, 0.2), body.v_template);
  try {
    read_rest_prototypes(tools::read_batch_outputs(tree.root().string()), body, {});
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find(tree.root().string() + ": no registered prototype"), std::string::npos)
        << error.what();
  }
}

TEST(TrainingSet, MeshOfAnotherModelFailsNamingTheFile) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  RandomModelSpec other_spec = RandomModelSpec::small();
  other_spec.num_vertices = 150;
  other_spec.muscle_vertex_count = 90;
  const model::BodyModel other = make_random_model(other_spec);
  BatchOutTree tree;
  write_registration(tree, other, "horse_0", "", "prototype", model::Params::zero(other), other.v_template);
  try {
    read_rest_prototypes(tools::read_batch_outputs(tree.root().string()), body, {});
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_EQ(std::string(error.what()), tree.path("horse_0/prototype/refined.ply") +
                                             ": 150 vertices, the model 'random-small' has 200: registered with "
                                             "another model?");
  }
}

TEST(ShapeLearning, RecoversTheMeanAndVariancesOfKnownShapes) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  const int V = body.num_vertices();
  // Two orthogonal directions: d1 moves x of the first half of the vertices, d2 y of the rest.
  Eigen::MatrixX3d d1 = Eigen::MatrixX3d::Zero(V, 3), d2 = Eigen::MatrixX3d::Zero(V, 3);
  d1.col(0).head(V / 2).setConstant(0.01);
  d2.col(1).tail(V - V / 2).setConstant(0.002);
  const double a[] = {-1.5, -0.5, 0.5, 1.5}, b[] = {1.0, -1.0, -1.0, 1.0};
  std::vector<RestPrototype> prototypes;
  for (int n = 0; n < 4; ++n)
    prototypes.push_back({"horse_" + std::to_string(n), "", body.v_template + a[n] * d1 + b[n] * d2});
  ShapeLearningOptions options;
  options.limb_scaling.push_back({"ear", {"Ear"}, 0.05, Eigen::Vector3d::Ones()});
  const ShapeLearningResult result = learn_shape_space(body, prototypes, options);
  EXPECT_LT((result.model.v_template - body.v_template).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(result.space.num_components(), 2);
  ASSERT_EQ(result.model.num_betas(), 3);
  EXPECT_EQ(result.beta_names, (std::vector<std::string>{"pca0", "pca1", "ear"}));
  // Sample variances (N - 1): a has 5/3, b has 4/3; times the squared direction norms.
  const double var1 = 5.0 / 3.0 * d1.squaredNorm(), var2 = 4.0 / 3.0 * d2.squaredNorm();
  EXPECT_NEAR(result.space.explained_variance_ratio[0], var1 / (var1 + var2), 1e-12);
  EXPECT_NEAR(result.space.explained_variance_ratio[1], var2 / (var1 + var2), 1e-12);
  EXPECT_NEAR(result.space.standard_deviations[0], std::sqrt(var1), 1e-12);
  ASSERT_EQ(result.leave_one_out.size(), 4u);
  // Three of the shapes span both directions, so each fourth is reconstructed exactly...
  for (const LeaveOneOutError& error : result.leave_one_out) EXPECT_LT(error.mean_mm, 1e-6) << error.horse;
  // ... unless it leaves a direction the others do not vary in.
  prototypes[3].vertices += 0.003 * Eigen::MatrixX3d::Ones(V, 3);
  const ShapeLearningResult off = learn_shape_space(body, prototypes, {});
  EXPECT_GT(off.leave_one_out[3].mean_mm, 1.0);
}

TEST(ShapeLearning, RefusesASinglePrototype) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  EXPECT_THROW(learn_shape_space(body, {{"horse_0", "", body.v_template}}, {}), Error);
}

// The muscle deformer a run's frames were made with, learned back from its registrations.
TEST(DeformationLearning, RecoversTheDeformerOfTheRegisteredFramesOnHeldOutFrames) {
  model::BodyModel fitted = make_random_model(RandomModelSpec::small());
  fitted.muscles.reset();  // The run registered without a deformer.
  model::BodyModel truth = fitted;
  truth.muscles = random_selected_deformer(fitted, 9);
  BatchOutTree tree;
  const Eigen::MatrixX3d personal = random_offsets(fitted.num_vertices(), 0.003, 4);
  std::filesystem::create_directories(tree.path("horse_0/prototype"));
  model::write_personal_shape(tree.path("horse_0/prototype/personal_shape.npy"), personal, fitted);
  for (int h = 0; h < 2; ++h) {
    const std::string horse = "horse_" + std::to_string(h);
    const Eigen::MatrixX3d shape = h == 0 ? personal : Eigen::MatrixX3d::Zero(fitted.num_vertices(), 3);
    for (int t = 0; t < 60; ++t) {
      model::Params params = small_pose(fitted, 1000 * h + t, 0.5);
      params.transl = Eigen::Vector3d(0.1 * t, 0.0, 0.2);
      const Eigen::MatrixX3d posed = model::evaluate(model::with_personal_shape(truth, shape), params).vertices;
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%06d", t);
      write_registration(tree, fitted, horse, "walk", name, params, posed);
    }
  }
  DeformationLearningOptions options;
  options.muscles.ridge = 0.0;
  options.muscles.boundary_edge_weight = 0.0;
  options.holdout.every_kth_frame = 5;
  options.holdout.horses = {"horse_1"};
  const DeformationLearningResult result =
      learn_deformations(tools::read_batch_outputs(tree.root().string()), fitted, options);
  EXPECT_EQ(result.training_frames, 48);
  ASSERT_EQ(result.held_out.size(), 12u + 60u);
  ASSERT_TRUE(result.model.has_muscles());
  for (const HeldOutFrameError& error : result.held_out) {
    EXPECT_GT(error.target_rms_mm, 1.0);
    // float32 PLY coordinates bound the recovery.
    EXPECT_LT(error.residual_rms_mm, 1e-2) << error.horse << "/" << error.frame;
  }
}

TEST(LearnCommand, RunWithoutPrototypesIsOneErrorLine) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  BatchOutTree tree;
  model::save_model_npz(body, tree.path("model.npz"));
  write_registration(tree, body, "horse_0", "walk", "frame_000000", small_pose(body, 1, 0.2), body.v_template);
  const testing::CommandRun run =
      testing::run_varen("learn shape " + tree.root().string() + " --model " + tree.path("model.npz"));
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.output, "error: " + tree.root().string() +
                            ": no registered prototype to learn from (OUT/<horse>/prototype/metrics.json with status "
                            "ok, of a horse not held out)\n");
}

TEST(LearnCommand, UnknownKindIsAUsageError) {
  BatchOutTree tree;
  const testing::CommandRun run = testing::run_varen("learn deformations " + tree.root().string() + " --kind skin");
  EXPECT_EQ(run.status, 2);
  EXPECT_EQ(run.output, "error: unknown deformer kind 'skin' (known: muscles, pose-blend-shapes, star)\n");
}

}  // namespace
}  // namespace varen::learning

// The least-squares learners recover known linear deformers from exact targets.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "random_deformer.h"
#include "support/test_models.h"
#include "varen/learning/deformation_features.h"
#include "varen/learning/deformation_statistics.h"
#include "varen/learning/muscle_learning.h"
#include "varen/learning/pose_blend_shape_learning.h"
#include "varen/learning/star_learning.h"
#include "varen/model/error.h"

namespace varen::learning {
namespace {

using testing::make_random_model;
using testing::make_random_params;
using testing::RandomModelSpec;

// dv (3V, vertex-major) of `deformer` for features b.
Eigen::VectorXd muscle_offsets(const model::MuscleDeformer& deformer, int num_vertices, const Eigen::VectorXd& b) {
  Eigen::VectorXd dv = Eigen::VectorXd::Zero(3 * num_vertices);
  for (int i = 0; i < deformer.num_muscles(); ++i) {
    const Eigen::VectorXd weighted =
        deformer.A.row(i).transpose().cwiseProduct(deformer.W_m.row(i).transpose()).cwiseProduct(b);
    const Eigen::VectorXd local = deformer.decoders[i] * weighted;
    for (size_t r = 0; r < deformer.vertex_lists[i].size(); ++r)
      dv.segment<3>(3 * deformer.vertex_lists[i][r]) = local.segment<3>(3 * r);
  }
  return dv;
}

TEST(MuscleLearning, RecoversKnownDecodersFromExactTargets) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  const model::MuscleDeformer truth = random_selected_deformer(body, 3);
  DeformationStatistics statistics(3 * body.num_vertices(), truth.num_features());
  for (std::uint32_t t = 0; t < 120; ++t) {
    const Eigen::VectorXd b = muscle_features(make_random_params(body, 100 + t), body.num_joints());
    statistics.add(b, muscle_offsets(truth, body.num_vertices(), b));
  }
  MuscleLearningOptions options;
  options.ridge = 0.0;
  options.boundary_edge_weight = 0.0;
  const MuscleLearningResult learned = learn_muscle_deformer(body, statistics, options);
  ASSERT_EQ(learned.deformer.num_muscles(), truth.num_muscles());
  for (int i = 0; i < truth.num_muscles(); ++i) {
    EXPECT_EQ(learned.deformer.vertex_lists[i], truth.vertex_lists[i]);
    if (truth.decoders[i].size() == 0) continue;
    EXPECT_LT((learned.deformer.decoders[i] - truth.decoders[i]).cwiseAbs().maxCoeff(), 1e-6) << "muscle " << i;
  }
  EXPECT_LT(learned.training_rms_mm, 1e-3);
  EXPECT_GT(learned.training_target_rms_mm, 1.0);
}

TEST(MuscleLearning, SelectionReadsThePartsNeighboursAndBetas) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  // One muscle over the vertices of part "Neck" only: it reads Neck, its parent Spine and its child Head.
  model::BodyModel one = body;
  one.muscles.reset();
  one.muscle_labels = Eigen::VectorXi::Constant(body.num_vertices(), -1);
  for (int v : body.parts.at("Neck")) one.muscle_labels[v] = 0;
  const Eigen::MatrixXd selection = initial_muscle_selection(one, muscle_vertex_lists(one));
  ASSERT_EQ(selection.rows(), 1);
  const int P = 4 * (body.num_joints() - 1) + 2;
  ASSERT_EQ(selection.cols(), P);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(P);
  for (const char* joint : {"Spine", "Neck", "Head"}) expected.segment<4>(4 * (body.joint_index(joint) - 1)).setOnes();
  expected.tail<2>().setOnes();
  EXPECT_EQ(selection.row(0).transpose(), expected);
}

TEST(MuscleLearning, BoundaryTermShortensBoundaryEdges) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  const model::MuscleDeformer truth = random_selected_deformer(body, 5);
  DeformationStatistics statistics(3 * body.num_vertices(), truth.num_features());
  std::vector<Eigen::VectorXd> features;
  for (std::uint32_t t = 0; t < 60; ++t) {
    features.push_back(muscle_features(make_random_params(body, 300 + t), body.num_joints()));
    statistics.add(features.back(), muscle_offsets(truth, body.num_vertices(), features.back()));
  }
  // Summed squared dv edge lengths over the triangles spanning two labels.
  auto boundary_energy = [&](const model::MuscleDeformer& deformer) {
    double energy = 0.0;
    for (const Eigen::VectorXd& b : features) {
      const Eigen::VectorXd dv = muscle_offsets(deformer, body.num_vertices(), b);
      for (Eigen::Index f = 0; f < body.faces.rows(); ++f) {
        const int a = body.faces(f, 0), c = body.faces(f, 1), e = body.faces(f, 2);
        auto label = [&](int v) { return body.muscle_labels[v]; };
        if (label(a) == label(c) && label(c) == label(e)) continue;
        for (const auto& [u, v] : {std::make_pair(a, c), std::make_pair(c, e), std::make_pair(e, a)})
          energy += (dv.segment<3>(3 * u) - dv.segment<3>(3 * v)).squaredNorm();
      }
    }
    return energy;
  };
  MuscleLearningOptions free;
  free.boundary_edge_weight = 0.0;
  MuscleLearningOptions coupled;
  coupled.boundary_edge_weight = 10.0;
  coupled.boundary_iterations = 30;
  const MuscleLearningResult loose = learn_muscle_deformer(body, statistics, free);
  const MuscleLearningResult tight = learn_muscle_deformer(body, statistics, coupled);
  EXPECT_GT(tight.boundary_vertices, 0);
  EXPECT_LT(boundary_energy(tight.deformer), 0.2 * boundary_energy(loose.deformer));
  EXPECT_GT(tight.training_rms_mm, loose.training_rms_mm);  // The smoothing costs data fit.
}

TEST(MuscleLearning, RefusesStatisticsOfAnotherModel) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  DeformationStatistics statistics(3 * (body.num_vertices() + 1), 4 * (body.num_joints() - 1) + 2);
  statistics.add(Eigen::VectorXd::Ones(statistics.num_features()), Eigen::VectorXd::Zero(statistics.target_size()));
  EXPECT_THROW(learn_muscle_deformer(body, statistics, {}), Error);
}

TEST(StarLearning, GroupsCoverEveryVertexOnceAndReadTheirJointsNeighbours) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  const Eigen::MatrixX3d joints = body.J_regressor * body.v_template;
  const double radius = 0.5 * (joints.colwise().maxCoeff() - joints.colwise().minCoeff()).norm();
  const StarGroups groups = star_vertex_groups(body, radius);
  std::vector<int> seen(body.num_vertices(), 0);
  for (const std::vector<int>& list : groups.vertex_lists)
    for (int v : list) ++seen[v];
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), body.num_vertices());
  // The vertex nearest to joint Neck reads Neck, its parent Spine and its child Head.
  const int neck = body.joint_index("Neck");
  Eigen::Index nearest = 0;
  (body.v_template.rowwise() - joints.row(neck)).rowwise().norm().minCoeff(&nearest);
  for (size_t i = 0; i < groups.vertex_lists.size(); ++i) {
    if (std::find(groups.vertex_lists[i].begin(), groups.vertex_lists[i].end(), nearest) ==
        groups.vertex_lists[i].end())
      continue;
    for (const char* joint : {"Spine", "Neck", "Head"})
      EXPECT_EQ(groups.selection(i, 4 * (body.joint_index(joint) - 1)), 1.0) << joint;
    EXPECT_EQ(groups.selection(i, groups.selection.cols() - 1), 1.0);
  }
  EXPECT_THROW(star_vertex_groups(body, 0.0), Error);
}

TEST(StarLearning, RecoversAKnownDeformerOfItsFormFromExactTargets) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  const StarGroups groups = star_vertex_groups(body, 0.3);
  model::MuscleDeformer truth;
  truth.vertex_lists = groups.vertex_lists;
  truth.A = truth.W_m = groups.selection;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> uniform(-0.01, 0.01);
  for (size_t i = 0; i < groups.vertex_lists.size(); ++i) {
    Eigen::MatrixXd decoder(3 * groups.vertex_lists[i].size(), groups.selection.cols());
    for (Eigen::Index k = 0; k < decoder.size(); ++k)
      decoder.data()[k] = groups.selection(i, k / decoder.rows()) * uniform(random);
    truth.decoders.push_back(decoder);
  }
  DeformationStatistics statistics(3 * body.num_vertices(), truth.num_features());
  for (std::uint32_t t = 0; t < 120; ++t) {
    const Eigen::VectorXd b = muscle_features(make_random_params(body, 700 + t), body.num_joints());
    statistics.add(b, muscle_offsets(truth, body.num_vertices(), b));
  }
  StarLearningOptions options;
  options.activation_radius = 0.3;
  options.fit.ridge = 0.0;
  options.fit.boundary_edge_weight = 0.0;
  const MuscleLearningResult learned = learn_star_deformer(body, statistics, options);
  ASSERT_EQ(learned.deformer.num_muscles(), truth.num_muscles());
  for (int i = 0; i < truth.num_muscles(); ++i)
    EXPECT_LT((learned.deformer.decoders[i] - truth.decoders[i]).cwiseAbs().maxCoeff(), 1e-6) << "group " << i;
}

TEST(PoseBlendShapeLearning, RecoversKnownPosedirsFromExactTargets) {
  const model::BodyModel body = make_random_model(RandomModelSpec::small());
  ASSERT_TRUE(body.has_pose_blend_shapes());
  DeformationStatistics statistics(3 * body.num_vertices(), 9 * (body.num_joints() - 1));
  for (std::uint32_t t = 0; t < 150; ++t) {
    const Eigen::VectorXd f = pose_blend_features(make_random_params(body, 500 + t), body.num_joints());
    statistics.add(f, body.posedirs * f);
  }
  PoseBlendShapeLearningOptions options;
  options.ridge = 0.0;
  const PoseBlendShapeLearningResult learned = learn_pose_blend_shapes(statistics, options);
  EXPECT_LT((learned.posedirs - body.posedirs).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(learned.training_rms_mm, 1e-3);
}

TEST(DeformationStatistics, RefusesAFrameOfTheWrongSize) {
  DeformationStatistics statistics(6, 3);
  EXPECT_THROW(statistics.add(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(6)), Error);
  EXPECT_THROW(statistics.gram(), Error);
}

}  // namespace
}  // namespace varen::learning

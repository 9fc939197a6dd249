// Landmarks placed on a fitted mesh (landmark_placement.h), on the capsule horse: each annotated
// landmark moves to the low-resolution vertex nearest its annotation, and keeps the model's vertex
// when the annotation is off the fitted surface.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/capsule_horse_model.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/registration/landmark_placement.h"

namespace varen::registration {
namespace {

const model::BodyModel& capsule_horse() {
  static const model::BodyModel m = testing::make_capsule_horse_model(8);
  return m;
}

Eigen::MatrixX3d rest_mesh(const model::BodyModel& m) { return model::evaluate(m, model::Params::zero(m)).vertices; }

TEST(LandmarkPlacement, MovesEachLandmarkToTheVertexNearestItsAnnotation) {
  const model::BodyModel& m = capsule_horse();
  const Eigen::MatrixX3d mesh = rest_mesh(m);
  const int tail_vertex = m.landmark_vertex("tail_tip");
  // Another vertex of the model, 2 mm off it along y: this horse's tail tip as annotated.
  const int other = m.landmark_vertex("lfront_foot_tip") == 0 ? 1 : 0;
  const Eigen::Vector3d annotation = mesh.row(other).transpose() + Eigen::Vector3d(0, 0.002, 0);
  const auto placed = place_landmarks(m, mesh, {{"tail_tip", annotation}});
  ASSERT_EQ(placed.size(), 1u);
  const PlacedLandmark& tail = placed.at("tail_tip");
  EXPECT_EQ(tail.model_vertex, tail_vertex);
  EXPECT_EQ(tail.vertex, other);
  EXPECT_NEAR(tail.annotation_distance_mm, 2.0, 1e-9);
  EXPECT_NEAR(tail.model_vertex_distance_mm, 1e3 * (mesh.row(tail_vertex).transpose() - annotation).norm(), 1e-9);
  // As the horse's landmark definitions: the tail tip moved, every other landmark the model's.
  std::map<std::string, int> expected = m.landmarks;
  expected["tail_tip"] = other;
  EXPECT_EQ(placed_landmark_vertices(m, mesh, {{"tail_tip", annotation}}), expected);
}

TEST(LandmarkPlacement, PicksOnlyVerticesOfTheLowResolutionPrefix) {
  model::BodyModel m = capsule_horse();
  m.low_res_vertex_count = m.num_vertices() / 2;
  const Eigen::MatrixX3d mesh = rest_mesh(m);
  // A vertex outside the prefix with prefix vertices within the reach around it.
  Eigen::Vector3d annotation = Eigen::Vector3d::Zero();
  Eigen::Index nearest = -1;
  for (int v = m.low_res_vertex_count; v < m.num_vertices() && nearest < 0; ++v) {
    Eigen::Index candidate = 0;
    const double squared =
        (mesh.topRows(m.low_res_vertex_count).rowwise() - mesh.row(v)).rowwise().squaredNorm().minCoeff(&candidate);
    if (std::sqrt(squared) < 0.02) {
      annotation = mesh.row(v).transpose();
      nearest = candidate;
    }
  }
  ASSERT_GE(nearest, 0);
  EXPECT_EQ(place_landmarks(m, mesh, {{"lear_tip", annotation}}).at("lear_tip").vertex, static_cast<int>(nearest));
}

TEST(LandmarkPlacement, AnAnnotationOffTheSurfaceKeepsTheModelVertex) {
  const model::BodyModel& m = capsule_horse();
  const Eigen::MatrixX3d mesh = rest_mesh(m);
  const int ear = m.landmark_vertex("lear_tip");
  // Half a metre above the ear tip: nothing of the fit lies there.
  const Eigen::Vector3d annotation = mesh.row(ear).transpose() + Eigen::Vector3d(0, 0.5, 0);
  const PlacedLandmark placed = place_landmarks(m, mesh, {{"lear_tip", annotation}}).at("lear_tip");
  EXPECT_EQ(placed.vertex, ear);
  EXPECT_NEAR(placed.annotation_distance_mm, 500.0, 1e-6);
  EXPECT_NEAR(placed.model_vertex_distance_mm, 500.0, 1e-6);
  // With a reach beyond that distance the vertex nearest the annotation wins.
  LandmarkPlacementOptions far;
  far.max_annotation_distance_mm = 600.0;
  Eigen::Index nearest = 0;
  (mesh.rowwise() - annotation.transpose()).rowwise().squaredNorm().minCoeff(&nearest);
  EXPECT_EQ(place_landmarks(m, mesh, {{"lear_tip", annotation}}, far).at("lear_tip").vertex, static_cast<int>(nearest));
}

TEST(LandmarkPlacement, RejectsAnotherMeshNaNUnknownNamesAndABadReach) {
  const model::BodyModel& m = capsule_horse();
  const Eigen::MatrixX3d mesh = rest_mesh(m);
  const Landmarks ear_tip = {{"lear_tip", mesh.row(m.landmark_vertex("lear_tip")).transpose()}};
  EXPECT_THROW(place_landmarks(m, mesh.topRows(10), ear_tip), Error);
  Eigen::MatrixX3d broken = mesh;
  broken(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(place_landmarks(m, broken, ear_tip), Error);
  EXPECT_THROW(place_landmarks(m, mesh, {{"wing_tip", Eigen::Vector3d::Zero()}}), Error);
  LandmarkPlacementOptions none;
  none.max_annotation_distance_mm = 0.0;
  EXPECT_THROW(place_landmarks(m, mesh, ear_tip, none), Error);
}

}  // namespace
}  // namespace varen::registration

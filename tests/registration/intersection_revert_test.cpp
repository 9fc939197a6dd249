// Reverting the self-intersections a deformation made, on a tube whose wall is pushed through the
// opposite wall: none may be left, and vertices away from the dent keep their deformed positions.

#include <gtest/gtest.h>

#include <cmath>

#include "tube_model.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/registration/intersection_revert.h"
#include "varen/registration/mesh_checks.h"
#include "varen/registration/refine.h"

namespace varen::registration {
namespace {

constexpr int kRings = 30;
constexpr int kAround = 16;

// The tube with a twisted offset along it (so every vertex moved) and vertices of ring `ring`,
// angles -1..1 around 0, pushed through the opposite wall.
Eigen::MatrixX3d dented(const model::BodyModel& tube, int ring) {
  Eigen::MatrixX3d vertices = tube.v_template;
  for (Eigen::Index v = 0; v < vertices.rows(); ++v) vertices(v, 1) += 0.001 * vertices(v, 0);
  for (int a : {kAround - 1, 0, 1}) {
    const int v = ring * kAround + a;
    const Eigen::RowVector3d axis_point(vertices(v, 0), 0.0, 0.0);
    vertices.row(v) = axis_point + 2.5 * (axis_point - vertices.row(v));
  }
  return vertices;
}

// A refinement loose enough to follow a scan of the dented wall through the other side.
RefineOptions wall_following_options() {
  RefineOptions options;
  options.max_distance = 0.5;
  options.robust_scale = 0.2;
  options.arap_weight = 0.01;
  options.coupling_weight = 1e-4;
  options.max_normal_angle_deg = 180.0;  // Keep the pairs of the wall pushed through.
  options.outer_iterations = 10;
  return options;
}

TEST(IntersectionRevert, NoNewIntersectionIsLeftAndFarVerticesKeepTheirPlace) {
  const model::BodyModel tube = testing::make_tube_model(kRings, kAround);
  const Eigen::MatrixX3d deformed = dented(tube, 15);
  ASSERT_GT(check_deformation(tube.v_template, deformed, tube.faces).new_self_intersections, 0);

  const IntersectionRevertResult result = revert_new_self_intersections(tube.v_template, deformed, tube.faces);
  EXPECT_GT(result.new_self_intersections_before, 0);
  EXPECT_EQ(result.new_self_intersections, 0);
  EXPECT_EQ(check_deformation(tube.v_template, result.vertices, tube.faces).new_self_intersections, 0);
  EXPECT_GE(result.rounds, 1);
  EXPECT_GT(result.reverted_vertices, 0);
  EXPECT_LT(result.reverted_vertices, tube.num_vertices() / 2);
  // Rings 0-5 and 25-29 lie farther than any first blend from ring 15.
  for (int ring : {0, 5, 25, 29})
    for (int a = 0; a < kAround; ++a) {
      const int v = ring * kAround + a;
      EXPECT_EQ(result.vertices.row(v), deformed.row(v)) << "vertex " << v;
    }
}

TEST(IntersectionRevert, BlendsMoveTowardsTheBlendTargetAndFallBackToTheReference) {
  const model::BodyModel tube = testing::make_tube_model(kRings, kAround);
  const Eigen::MatrixX3d deformed = dented(tube, 15);
  Eigen::MatrixX3d target = tube.v_template;
  target.col(2) *= 1.05;  // Between the two and free of intersections.
  const IntersectionRevertResult towards_target =
      revert_new_self_intersections(tube.v_template, deformed, tube.faces, {}, &target);
  EXPECT_EQ(towards_target.new_self_intersections, 0);
  for (int a : {kAround - 1, 0, 1}) {
    const int v = 15 * kAround + a;  // A pushed vertex: wholly reverted, to the target.
    EXPECT_LT((towards_target.vertices.row(v) - target.row(v)).norm(), 1e-12) << "vertex " << v;
  }
  // A target that intersects as the deformed mesh does cannot help: every vertex returns to the reference.
  const IntersectionRevertResult fallback =
      revert_new_self_intersections(tube.v_template, deformed, tube.faces, {}, &deformed);
  EXPECT_EQ(fallback.new_self_intersections, 0);
  EXPECT_EQ(fallback.vertices, tube.v_template);
  EXPECT_EQ(fallback.reverted_vertices, tube.num_vertices());
}

TEST(IntersectionRevert, AMeshWithoutNewIntersectionsIsUnchanged) {
  const model::BodyModel tube = testing::make_tube_model(kRings, kAround);
  Eigen::MatrixX3d deformed = tube.v_template;
  deformed.col(2) *= 1.1;
  const IntersectionRevertResult result = revert_new_self_intersections(tube.v_template, deformed, tube.faces);
  EXPECT_EQ(result.new_self_intersections_before, 0);
  EXPECT_EQ(result.rounds, 0);
  EXPECT_EQ(result.reverted_vertices, 0);
  EXPECT_EQ(result.vertices, deformed);
}

TEST(IntersectionRevert, NonManifoldFacesAreLeftAloneAndBadShapesThrow) {
  const model::BodyModel tube = testing::make_tube_model(kRings, kAround);
  Eigen::MatrixX3i fan(3, 3);
  fan << 0, 1, 2, 0, 1, 3, 0, 1, 4;
  const IntersectionRevertResult result = revert_new_self_intersections(tube.v_template, tube.v_template, fan);
  EXPECT_EQ(result.new_self_intersections, -1);
  EXPECT_EQ(result.vertices, tube.v_template);
  EXPECT_THROW(revert_new_self_intersections(tube.v_template, tube.v_template.topRows(10), tube.faces), Error);
}

// The refinement follows a scan of the dented tube, so its own solve passes the wall through the
// other side; its revert must leave none, and switching the revert off must show them.
TEST(IntersectionRevert, TheRefinementLeavesNoNewIntersection) {
  const model::BodyModel tube = testing::make_tube_model(kRings, kAround);
  model::TriangleMesh truth;
  truth.vertices = dented(tube, 15);
  truth.faces = tube.faces;
  const model::PointCloud scan = cleaning::sample_mesh_surface(truth, 6000, 3);
  RefineOptions options = wall_following_options();
  options.intersection_revert_rings = 0;
  const RefineResult kept = refine_mesh(tube.v_template, tube.faces, {}, scan, options);
  ASSERT_GT(kept.check.new_self_intersections, 0);
  EXPECT_EQ(kept.intersections_reverted, 0);

  options.intersection_revert_rings = 4;
  const RefineResult reverted = refine_mesh(tube.v_template, tube.faces, {}, scan, options);
  EXPECT_EQ(reverted.check.new_self_intersections, 0);
  EXPECT_EQ(reverted.intersections_reverted, kept.check.new_self_intersections);
  EXPECT_GT(reverted.reverted_vertices, 0);
}

// A coarse stage that passes the wall through hands the next stage a surface without that
// intersection: the last revert then blends towards a clean start, and the girth the stages
// gained away from the dent is kept instead of falling back to the start everywhere.
TEST(IntersectionRevert, ACoarseStageHandsTheNextOneASurfaceWithoutItsIntersections) {
  const model::BodyModel tube = testing::make_tube_model(kRings, kAround);
  model::TriangleMesh truth;
  truth.vertices = dented(tube, 15);
  truth.vertices.rightCols(2) *= 1.1;  // A tenth more girth everywhere.
  truth.faces = tube.faces;
  const model::PointCloud scan = cleaning::sample_mesh_surface(truth, 6000, 3);
  const RefineOptions coarse = wall_following_options();
  RefineOptions options = coarse;
  options.coarse_stages = {coarse};
  options.coarse_stages_above = 0.0;
  const RefineResult result = refine_mesh(tube.v_template, tube.faces, {}, scan, options);
  ASSERT_EQ(result.coarse_stages_run, 1);
  EXPECT_GT(result.intersections_reverted, 0);
  EXPECT_EQ(result.check.new_self_intersections, 0);
  // The rings far from the dent reach the wider truth.
  double start_error = 0.0, refined_error = 0.0;
  int far = 0;
  for (int ring = 0; ring < kRings; ++ring) {
    if (std::abs(ring - 15) < 8) continue;
    for (int a = 0; a < kAround; ++a, ++far) {
      const int v = ring * kAround + a;
      start_error += (tube.v_template.row(v) - truth.vertices.row(v)).norm();
      refined_error += (result.vertices.row(v) - truth.vertices.row(v)).norm();
    }
  }
  ASSERT_GT(far, 0);
  EXPECT_LT(refined_error, 0.3 * start_error) << "start " << start_error / far << " refined " << refined_error / far;
}

}  // namespace
}  // namespace varen::registration

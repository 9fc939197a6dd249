// Model-free refinement on a smooth tube whose "true" surface is the model mesh plus a smooth
// offset along the normals (which no model parameter can express): the refinement must recover it
// far below the model's error, fall back to the model in a hole, keep fixed vertices, and leave
// no flipped or self-intersecting faces.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

#include "tube_model.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/registration/arap.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/mesh_checks.h"
#include "varen/registration/refine.h"
#include "varen/tools/simulator/offset_field.h"

namespace varen::registration {
namespace {

constexpr double kNoise = 0.001;            // Metres, Gaussian along the true normal.
constexpr double kDetailAmplitude = 0.006;  // Metres, largest |offset|.

struct Scene {
  model::BodyModel model;
  Eigen::MatrixX3d model_vertices;  // The "model fit": the tube posed by params.
  Eigen::MatrixX3d truth;           // model_vertices + smooth offset along the normals.
  Eigen::VectorXd offsets;
};

Scene make_scene() {
  Scene s;
  s.model = testing::make_tube_model(60, 40);
  model::Params params = model::Params::zero(s.model);
  params.body_pose.row(2) << 0.0, 0.0, 0.3;  // Bend the neck so the rest shape is not the template.
  s.model_vertices = model::evaluate(s.model, params).vertices;
  tools::OffsetFieldOptions field;
  field.amplitude = kDetailAmplitude;
  field.bumps = 12;
  field.bump_radius = 0.15;
  tools::SynthRandom random(5);
  s.offsets = tools::smooth_offset_field(s.model_vertices, field, random);
  const Eigen::MatrixX3d normals = vertex_normals(s.model_vertices, s.model.faces);
  s.truth = s.model_vertices + (normals.array().colwise() * s.offsets.array()).matrix();
  return s;
}

// Points on the true surface with range-like noise along their normal; none within `hole_radius`
// of `hole_center`.
model::PointCloud scan_of(const Scene& s, int count, const Eigen::Vector3d& hole_center = Eigen::Vector3d::Zero(),
                          double hole_radius = 0.0) {
  model::TriangleMesh truth;
  truth.vertices = s.truth;
  truth.faces = s.model.faces;
  model::PointCloud sampled = cleaning::sample_mesh_surface(truth, count, 3);
  std::mt19937 generator(9);
  std::normal_distribution<double> noise(0.0, kNoise);
  model::PointCloud scan;
  std::vector<Eigen::Vector3d> points, normals;
  for (Eigen::Index i = 0; i < sampled.size(); ++i) {
    const Eigen::Vector3d p = sampled.points.row(i), n = sampled.normals.row(i);
    if (hole_radius > 0.0 && (p - hole_center).norm() < hole_radius) continue;
    points.push_back(p + noise(generator) * n);
    normals.push_back(n);
  }
  scan.points.resize(static_cast<Eigen::Index>(points.size()), 3);
  scan.normals.resize(scan.points.rows(), 3);
  for (size_t i = 0; i < points.size(); ++i) {
    scan.points.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
    scan.normals.row(static_cast<Eigen::Index>(i)) = normals[i].transpose();
  }
  return scan;
}

double mean_error(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) { return (a - b).rowwise().norm().mean(); }

TEST(Arap, RigidMotionHasZeroEnergyAndItsRotationIsRecovered) {
  const model::BodyModel tube = testing::make_tube_model(12, 10);
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  const Eigen::MatrixX3d moved =
      (tube.v_template * rotation.transpose()).rowwise() + Eigen::RowVector3d(0.1, -0.2, 0.3);
  const Eigen::SparseMatrix<double> weights = cotangent_weights(tube.v_template, tube.faces);
  const Rotations rotations = arap_rotations(weights, tube.v_template, moved, 2);
  for (const Eigen::Matrix3d& r : rotations) EXPECT_LT((r - rotation).norm(), 1e-9);
  EXPECT_LT(arap_energy(weights, tube.v_template, moved, rotations), 1e-20);
  // Stretching is not rigid: the energy becomes positive.
  EXPECT_GT(arap_energy(weights, tube.v_template, 1.1 * moved, arap_rotations(weights, tube.v_template, 1.1 * moved)),
            1e-6);
}

TEST(Arap, CotangentWeightsOfAnEquilateralPairAreHalfCotSixtyEach) {
  Eigen::MatrixX3d v(4, 3);
  v << 0, 0, 0, 1, 0, 0, 0.5, std::sqrt(3.0) / 2, 0, 0.5, -std::sqrt(3.0) / 2, 0;
  Eigen::MatrixX3i f(2, 3);
  f << 0, 1, 2, 1, 0, 3;
  const Eigen::SparseMatrix<double> w = cotangent_weights(v, f);
  const double half_cot60 = 0.5 / std::sqrt(3.0);
  EXPECT_NEAR(w.coeff(0, 1), 2 * half_cot60, 1e-12);  // The shared edge faces two 60-degree angles.
  EXPECT_NEAR(w.coeff(0, 2), half_cot60, 1e-12);
  EXPECT_NEAR(w.coeff(3, 1), half_cot60, 1e-12);
  EXPECT_EQ(w.coeff(2, 3), 0.0);  // Not an edge.
  const Eigen::SparseMatrix<double> laplacian = cotangent_laplacian(w);
  EXPECT_NEAR((laplacian * Eigen::VectorXd::Ones(4)).norm(), 0.0, 1e-12);
}

TEST(Refine, RecoversASmoothOffsetTheModelCannotExpress) {
  const Scene s = make_scene();
  const model::PointCloud scan = scan_of(s, 40000);
  const RefineResult result = refine_mesh(s.model_vertices, s.model.faces, {}, scan);
  const double model_error = mean_error(s.model_vertices, s.truth);
  const double refined_error = mean_error(result.vertices, s.truth);
  EXPECT_GT(model_error, 0.0015);
  // ~17 noisy points per vertex average to ~0.25 mm; the offset itself must be gone.
  EXPECT_LT(refined_error, 0.15 * model_error) << "model " << model_error << " refined " << refined_error;
  // Scan points lie within the noise of the refined surface: mean |N(0, 1 mm)| = 0.8 mm.
  EXPECT_LT(result.metrics.scan_to_mesh.mean, 1.15 * std::sqrt(2.0 / M_PI) * kNoise * 1e3);
  EXPECT_GT(result.model_metrics.scan_to_mesh.mean, result.metrics.scan_to_mesh.mean + 1.0);
  EXPECT_EQ(result.check.flipped_faces, 0);
  EXPECT_EQ(result.check.new_self_intersections, 0);
  EXPECT_EQ(result.has_data.sum(), s.model_vertices.rows());
  EXPECT_LT((result.displacement - (result.vertices - s.model_vertices)).norm(), 1e-12);
}

TEST(Refine, StopsOnceMostVerticesHaveSettled) {
  const Scene s = make_scene();
  const model::PointCloud scan = scan_of(s, 40000);
  RefineOptions options;
  options.compute_metrics = false;
  options.tolerance = 0.0;
  const RefineResult every = refine_mesh(s.model_vertices, s.model.faces, {}, scan, options);
  EXPECT_EQ(every.iterations, options.outer_iterations);
  options.tolerance = 1.0;  // Any first update moves less than a metre.
  EXPECT_EQ(refine_mesh(s.model_vertices, s.model.faces, {}, scan, options).iterations, 1);
  options.tolerance = 1e-4;
  const RefineResult settled = refine_mesh(s.model_vertices, s.model.faces, {}, scan, options);
  EXPECT_GT(settled.iterations, 1);
  EXPECT_LT(settled.iterations, options.outer_iterations);
  // What the skipped updates would have moved is below the tolerance for most vertices.
  EXPECT_LT(mean_error(settled.vertices, s.truth), 1.05 * mean_error(every.vertices, s.truth));
}

// Where the holes of the tests below are cut: the true surface at the offset's peak.
Eigen::Vector3d largest_offset_point(const Scene& s) {
  Eigen::Index peak = 0;
  s.offsets.cwiseAbs().maxCoeff(&peak);
  return s.truth.row(peak).transpose();
}

TEST(Refine, HolesFallBackToTheModel) {
  const Scene s = make_scene();
  const Eigen::Vector3d center = largest_offset_point(s);
  const double hole_radius = 0.1;
  const RefineResult result = refine_mesh(s.model_vertices, s.model.faces, {}, scan_of(s, 40000, center, hole_radius));
  double deep_offset = 0.0, deep_displacement = 0.0, outside_error = 0.0;
  int deep = 0, outside = 0;
  for (Eigen::Index v = 0; v < s.truth.rows(); ++v) {
    const double r = (s.model_vertices.row(v).transpose() - center).norm();
    if (r < hole_radius - 0.025) {
      deep_offset += std::abs(s.offsets[v]);
      deep_displacement += result.displacement.row(v).norm();
      ++deep;
      EXPECT_EQ(result.has_data[v], 0) << v;
    } else if (r > hole_radius + 0.03) {
      outside_error += (result.vertices.row(v) - s.truth.row(v)).norm();
      ++outside;
    }
  }
  ASSERT_GT(deep, 20);
  // Inside the hole the result stays at the model (which is off by the offset there) ...
  EXPECT_LT(deep_displacement, 0.15 * deep_offset) << deep_displacement / deep << " vs " << deep_offset / deep;
  // ... while everywhere else it follows the scan.
  EXPECT_LT(outside_error / outside, 0.15 * mean_error(s.model_vertices, s.truth));
}

TEST(Refine, ExtendedHolesFollowTheSurfaceAroundThem) {
  const Scene s = make_scene();
  const Eigen::Vector3d center = largest_offset_point(s);
  const double hole_radius = 0.1;
  const model::PointCloud scan = scan_of(s, 40000, center, hole_radius);
  RefineOptions extended_options;
  extended_options.extend_without_data = true;
  const RefineResult held = refine_mesh(s.model_vertices, s.model.faces, {}, scan);
  const RefineResult extended = refine_mesh(s.model_vertices, s.model.faces, {}, scan, extended_options);
  double held_error = 0.0, extended_error = 0.0;
  int deep = 0;
  for (Eigen::Index v = 0; v < s.truth.rows(); ++v) {
    if ((s.model_vertices.row(v).transpose() - center).norm() >= hole_radius - 0.025) continue;
    held_error += (held.vertices.row(v) - s.truth.row(v)).norm();
    extended_error += (extended.vertices.row(v) - s.truth.row(v)).norm();
    ++deep;
  }
  ASSERT_GT(deep, 20);
  EXPECT_EQ(held.extended_vertices, 0);
  EXPECT_EQ(extended.extended_vertices, static_cast<int>(extended.has_data.size() - extended.has_data.sum()));
  EXPECT_GE(extended.extended_vertices, deep);
  // Deep in the hole the extension carries the offset the rim shows, which the held refinement
  // leaves at the model. The hole holds a bump's peak, which no rim shows, so part of it stays.
  EXPECT_LT(extended_error, 0.8 * held_error) << "held " << held_error / deep << " extended " << extended_error / deep;
  // Where the scan has data the two agree.
  for (Eigen::Index v = 0; v < s.truth.rows(); ++v) {
    if (!extended.has_data[v]) continue;
    ASSERT_LT((extended.vertices.row(v) - held.vertices.row(v)).norm(), 1e-12) << v;
  }
  EXPECT_EQ(extended.check.new_self_intersections, 0);
  EXPECT_EQ(extended.check.flipped_faces, 0);
}

TEST(Refine, FixedVerticesDoNotMove) {
  const Scene s = make_scene();
  std::vector<int> fixed;
  for (int v = 0; v < s.model_vertices.rows(); v += 7) fixed.push_back(v);
  const RefineResult result = refine_mesh(s.model_vertices, s.model.faces, fixed, scan_of(s, 20000));
  for (int v : fixed) EXPECT_EQ(result.displacement.row(v).norm(), 0.0) << v;
  double moved = 0.0;
  for (Eigen::Index v = 1; v < result.displacement.rows(); v += 7) moved += result.displacement.row(v).norm();
  EXPECT_GT(moved / static_cast<double>(fixed.size()), 0.001);
}

TEST(Refine, ModelFixedVerticesAreHonouredByRefineRegistration) {
  Scene s = make_scene();
  for (int v = 0; v < 40; ++v) s.model.fixed_vertices.push_back(v);
  model::Params params = model::Params::zero(s.model);
  params.body_pose.row(2) << 0.0, 0.0, 0.3;
  RefineOptions options;
  options.compute_metrics = false;
  const RefineResult result = refine_registration(s.model, params, scan_of(s, 20000), options);
  for (int v : s.model.fixed_vertices) EXPECT_EQ(result.displacement.row(v).norm(), 0.0);
  EXPECT_LT(mean_error(result.vertices, s.truth), 0.3 * mean_error(s.model_vertices, s.truth));
}

TEST(Refine, BadInputGivesOneClearError) {
  const Scene s = make_scene();
  EXPECT_THROW(
      {
        try {
          refine_mesh(s.model_vertices, s.model.faces, {}, model::PointCloud{});
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("no points"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
  // Params of another model (a different joint count) are rejected before any work.
  model::Params wrong = model::Params::zero(s.model);
  wrong.body_pose = Eigen::MatrixX3d::Zero(2, 3);
  EXPECT_THROW(refine_registration(s.model, wrong, scan_of(s, 1000)), Error);
  EXPECT_THROW(
      refine_mesh(s.model_vertices, s.model.faces, {static_cast<int>(s.model_vertices.rows())}, scan_of(s, 1000)),
      Error);
}

TEST(MeshChecks, FlipsAndSelfIntersectionsAreFound) {
  const model::BodyModel tube = testing::make_tube_model(12, 10);
  Eigen::MatrixX3d dented = tube.v_template;
  EXPECT_EQ(count_flipped_faces(tube.v_template, dented, tube.faces), 0);
  EXPECT_TRUE(self_intersecting_face_pairs(tube.v_template, tube.faces).empty());
  // Push one vertex through the opposite wall: its faces flip and cross the far side.
  const int v = 5 * 10;  // Ring 5, angle 0.
  const Eigen::RowVector3d axis_point(dented(v, 0), 0.0, 0.0);
  dented.row(v) = axis_point + 3.0 * (axis_point - dented.row(v));
  EXPECT_GT(count_flipped_faces(tube.v_template, dented, tube.faces), 0);
  const DeformationCheck check = check_deformation(tube.v_template, dented, tube.faces);
  EXPECT_EQ(check.reference_self_intersections, 0);
  EXPECT_GT(check.new_self_intersections, 0);
  // A non-manifold face set (one face repeated three times on an edge) cannot be checked: -1, no throw.
  Eigen::MatrixX3i fan(3, 3);
  fan << 0, 1, 2, 0, 1, 3, 0, 1, 4;
  EXPECT_THROW(self_intersecting_face_pairs(tube.v_template, fan), Error);
  EXPECT_EQ(check_deformation(tube.v_template, tube.v_template, fan).new_self_intersections, -1);
}

// The checks keep the CGAL mesh of the last faces they saw: answers must follow the faces asked
// about, also when another connectivity of the same size comes between.
TEST(MeshChecks, SelfIntersectionsFollowTheFacesAskedAbout) {
  const model::BodyModel tube = testing::make_tube_model(12, 10);
  Eigen::MatrixX3d dented = tube.v_template;
  const int v = 5 * 10;
  const Eigen::RowVector3d axis_point(dented(v, 0), 0.0, 0.0);
  dented.row(v) = axis_point + 3.0 * (axis_point - dented.row(v));
  const std::vector<std::pair<int, int>> pairs = self_intersecting_face_pairs(dented, tube.faces);
  ASSERT_FALSE(pairs.empty());

  // The same triangles listed in reverse order: face f becomes face F - 1 - f.
  const Eigen::Index F = tube.faces.rows();
  const Eigen::MatrixX3i reversed = tube.faces.colwise().reverse();
  std::vector<std::pair<int, int>> mapped;
  for (const auto& [f, g] : pairs)
    mapped.emplace_back(static_cast<int>(F - 1 - g), static_cast<int>(F - 1 - f));
  std::sort(mapped.begin(), mapped.end());
  EXPECT_EQ(self_intersecting_face_pairs(dented, reversed), mapped);
  EXPECT_EQ(self_intersecting_face_pairs(dented, tube.faces), pairs);

  // Another tube in between, then the first one's undented surface.
  const model::BodyModel other = testing::make_tube_model(8, 6);
  EXPECT_TRUE(self_intersecting_face_pairs(other.v_template, other.faces).empty());
  EXPECT_TRUE(self_intersecting_face_pairs(tube.v_template, tube.faces).empty());
  EXPECT_EQ(self_intersecting_face_pairs(dented, tube.faces), pairs);
}

}  // namespace
}  // namespace varen::registration

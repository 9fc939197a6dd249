// The personal shape on the tube model: a horse-like body whose true rest shape is the template
// plus a smooth offset of up to 3 cm that no betas express. Known answers: rest displacements
// that pose onto a target exactly, the true offset recovered from a posed target, and a personal
// shape fitted to one pose's scan that predicts the body at another pose.

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "tube_model.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/personal_shape.h"
#include "varen/model/shaped_rest.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/personal_shape_fit.h"
#include "varen/registration/refine.h"
#include "varen/registration/refine_config.h"
#include "varen/tools/simulator/offset_field.h"

namespace varen::registration {
namespace {

constexpr double kPersonalShapeAmplitude = 0.03;  // Metres: centimetres, out of reach of one fine refinement stage.

// The tube and a smooth rest offset along its rest normals.
struct Body {
  model::BodyModel model = testing::make_tube_model(60, 40);
  Eigen::MatrixX3d rest_offset;
};

Body make_body() {
  Body b;
  tools::OffsetFieldOptions field;
  field.amplitude = kPersonalShapeAmplitude;
  field.bumps = 6;
  field.bump_radius = 0.25;
  tools::SynthRandom random(11);
  const Eigen::VectorXd offsets = tools::smooth_offset_field(b.model.v_template, field, random);
  const Eigen::MatrixX3d normals = vertex_normals(b.model.v_template, b.model.faces);
  b.rest_offset = normals.array().colwise() * offsets.array();
  return b;
}

model::Params pose_a(const model::BodyModel& model) {
  model::Params p = model::Params::zero(model);
  p.body_pose.row(1) << 0.0, 0.0, 0.25;   // Spine.
  p.body_pose.row(2) << 0.0, 0.2, 0.3;    // Neck.
  p.body_pose.row(0) << 0.0, 0.0, -0.3;   // Tail.
  return p;
}

model::Params pose_b(const model::BodyModel& model) {
  model::Params p = model::Params::zero(model);
  p.global_orient << 0.1, -0.2, 0.05;
  p.transl << 0.2, 0.0, -0.1;
  p.body_pose.row(1) << 0.1, 0.0, -0.2;
  p.body_pose.row(2) << 0.0, -0.4, -0.1;
  p.body_pose.row(3) << 0.2, 0.0, 0.4;
  p.body_pose.row(0) << 0.0, 0.3, 0.2;
  return p;
}

model::PointCloud scan_of(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, int count) {
  model::TriangleMesh mesh;
  mesh.vertices = vertices;
  mesh.faces = faces;
  model::PointCloud scan = cleaning::sample_mesh_surface(mesh, count, 3);
  std::mt19937 generator(4);
  std::normal_distribution<double> noise(0.0, 0.0005);
  for (Eigen::Index i = 0; i < scan.size(); ++i)
    scan.points.row(i) += noise(generator) * scan.normals.row(i);
  return scan;
}

// Vertex to vertex: counts sliding along the surface too.
double mean_distance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return (a - b).rowwise().norm().mean();
}

// Vertices of `mesh` to the surface of `truth` (same faces).
double mean_surface_distance(const Eigen::MatrixX3d& mesh, const Eigen::MatrixX3d& truth,
                             const Eigen::MatrixX3i& faces) {
  std::vector<int> rows(static_cast<size_t>(mesh.rows()));
  for (size_t r = 0; r < rows.size(); ++r) rows[r] = static_cast<int>(r);
  double sum = 0.0;
  for (const SurfacePoint& p : closest_surface_points(truth, faces, mesh, rows)) sum += p.distance;
  return sum / static_cast<double>(rows.size());
}

// At a mild pose and at one that folds the tail and neck back on themselves, where the joints'
// shift moves the skin most.
TEST(PersonalShape, RestDisplacementsRecoverTheTrueOffsetFromAPosedMesh) {
  const Body b = make_body();
  model::Params folded = pose_a(b.model);
  folded.body_pose.row(0) << 0.0, 0.4, 2.6;  // Tail.
  folded.body_pose.row(2) << 0.0, 0.3, 1.8;  // Neck.
  for (const model::Params& params : {pose_a(b.model), folded}) {
    const Eigen::MatrixX3d posed = model::evaluate(model::with_personal_shape(b.model, b.rest_offset), params).vertices;
    const Eigen::MatrixX3d recovered = model::rest_displacements(b.model, params, posed);
    EXPECT_LT((recovered - b.rest_offset).rowwise().norm().maxCoeff(), 1e-10);
    const model::ModelOutput personal = model::evaluate(model::with_personal_shape(b.model, recovered), params);
    EXPECT_LT((personal.vertices - posed).rowwise().norm().maxCoeff(), 1e-10);
    // The skeleton is regressed from the personal surface.
    const model::ModelOutput plain = model::evaluate(b.model, params);
    const Eigen::MatrixX3d regressed_offset = b.model.J_regressor * recovered;
    EXPECT_LT((personal.rest_joints - plain.rest_joints - regressed_offset).norm(), 1e-12);
    EXPECT_GT(regressed_offset.norm(), 1e-3) << "the offset moves the joints: the test would not see them stay";
  }
}

// Offsets added in the rest pose with the joints held (what a pose-dependent deformer adds) are
// recovered with those joints: rest_pose_offsets moves no joint.
TEST(PersonalShape, RestPoseOffsetsHoldThePersonalModelsJoints) {
  const Body b = make_body();
  const model::BodyModel personal = model::with_personal_shape(b.model, b.rest_offset);
  const model::Params params = pose_a(b.model);
  const Eigen::MatrixX3d offsets = 0.5 * b.rest_offset.rowwise().reverse();
  model::ShapedRest shaped = model::shaped_rest(personal, params.betas);
  shaped.vertices += offsets;
  model::EvaluateOptions held;
  held.shaped_rest = &shaped;
  const Eigen::MatrixX3d posed = model::evaluate(personal, params, held).vertices;
  EXPECT_LT((model::rest_pose_offsets(personal, params, posed) - offsets).rowwise().norm().maxCoeff(), 1e-12);
  EXPECT_THROW(model::rest_pose_offsets(personal, params, Eigen::MatrixX3d::Zero(4, 3)), Error);
}

// A personal shape that moves the whole rest surface by d moves its skeleton with it, so at any
// pose the horse is the plain model's moved by d (the regressor's rows sum to one).
TEST(PersonalShape, MovesTheJointsWithTheSurface) {
  const Body b = make_body();
  const Eigen::Vector3d d(0.02, -0.01, 0.03);
  const Eigen::MatrixX3d shift = d.transpose().replicate(b.model.num_vertices(), 1);
  for (const model::Params& params : {pose_a(b.model), pose_b(b.model)}) {
    const model::ModelOutput moved = model::evaluate(model::with_personal_shape(b.model, shift), params);
    const model::ModelOutput plain = model::evaluate(b.model, params);
    EXPECT_LT((moved.vertices - plain.vertices - shift).rowwise().norm().maxCoeff(), 1e-12);
    EXPECT_LT((moved.rest_joints - plain.rest_joints - d.transpose().replicate(b.model.num_joints(), 1)).norm(), 1e-12);
  }
}

TEST(PersonalShape, BadDisplacementsGiveOneClearError) {
  const Body b = make_body();
  try {
    model::with_personal_shape(b.model, Eigen::MatrixX3d::Zero(5, 3), "horse_007 personal shape");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("horse_007 personal shape"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("got 5 x 3"), std::string::npos) << e.what();
  }
  Eigen::MatrixX3d nan = b.rest_offset;
  nan(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(model::with_personal_shape(b.model, nan), Error);
  EXPECT_THROW(model::rest_displacements(b.model, pose_a(b.model), Eigen::MatrixX3d::Zero(4, 3)), Error);
}

// The stages of share/configs/personal_shape.json.
RefineOptions shipped_personal_shape_options() {
  return read_refine_options(shipped_personal_shape_config_path());
}

TEST(PersonalShape, FittedAtOnePosePredictsTheBodyAtAnother) {
  const Body b = make_body();
  const model::BodyModel truth_model = model::with_personal_shape(b.model, b.rest_offset);
  const model::Params a = pose_a(b.model), other = pose_b(b.model);
  const model::PointCloud scan = scan_of(model::evaluate(truth_model, a).vertices, b.model.faces, 60000);

  const PersonalShapeResult personal = fit_personal_shape(b.model, a, scan, shipped_personal_shape_options());
  const model::BodyModel fitted = model::with_personal_shape(b.model, personal.displacements);
  const Eigen::MatrixX3d truth_b = model::evaluate(truth_model, other).vertices;
  const Eigen::MatrixX3d model_b = model::evaluate(b.model, other).vertices;
  const Eigen::MatrixX3d personal_b = model::evaluate(fitted, other).vertices;
  const double model_surface = mean_surface_distance(model_b, truth_b, b.model.faces);
  const double personal_surface = mean_surface_distance(personal_b, truth_b, b.model.faces);
  EXPECT_GT(model_surface, 0.005);
  EXPECT_LT(personal_surface, 0.15 * model_surface) << "model " << model_surface << " personal " << personal_surface;
  // Vertex to vertex the personal shape is off by what the refinement slid along the surface.
  const double model_error = mean_distance(model_b, truth_b);
  const double personal_error = mean_distance(personal_b, truth_b);
  EXPECT_LT(personal_error, 0.5 * model_error) << "model " << model_error << " personal " << personal_error;
  EXPECT_EQ(personal.refinement.check.new_self_intersections, 0);
  EXPECT_EQ(personal.refinement.check.flipped_faces, 0);
}

TEST(RefineStages, CoarseStagesReachAFitCentimetresAwayWhereOneFineStageCannot) {
  const Body b = make_body();
  // The fit's shape is off by the offset and its head and tail by a pose error: centimetres at the ends.
  const model::Params a = pose_a(b.model);
  model::Params true_pose = a;
  true_pose.body_pose.row(3) << 0.0, 0.0, 0.25;
  true_pose.body_pose.row(0) << 0.0, 0.15, -0.45;
  const Eigen::MatrixX3d truth =
      model::evaluate(model::with_personal_shape(b.model, b.rest_offset), true_pose).vertices;
  const model::PointCloud scan = scan_of(truth, b.model.faces, 60000);
  const Eigen::MatrixX3d start = model::evaluate(b.model, a).vertices;

  RefineOptions fine;
  const RefineResult one = refine_mesh(start, b.model.faces, {}, scan, fine);
  const RefineOptions staged = shipped_personal_shape_options();
  ASSERT_GE(staged.coarse_stages.size(), 2u);
  const RefineResult coarse_to_fine = refine_mesh(start, b.model.faces, {}, scan, staged);
  const Eigen::MatrixX3i& faces = b.model.faces;
  const double start_surface = mean_surface_distance(start, truth, faces);
  const double one_surface = mean_surface_distance(one.vertices, truth, faces);
  const double staged_surface = mean_surface_distance(coarse_to_fine.vertices, truth, faces);
  EXPECT_LT(staged_surface, 0.1 * start_surface) << "start " << start_surface << " staged " << staged_surface;
  EXPECT_LT(staged_surface, 0.5 * one_surface) << "one stage " << one_surface << " staged " << staged_surface;
  // Vertices slide along the surface with the stiff stages' weak coupling, but less far than one
  // fine stage leaves them off.
  const double one_error = mean_distance(one.vertices, truth);
  const double staged_error = mean_distance(coarse_to_fine.vertices, truth);
  EXPECT_LT(staged_error, 0.8 * one_error) << "one stage " << one_error << " staged " << staged_error;
  EXPECT_EQ(coarse_to_fine.check.new_self_intersections, 0);
  EXPECT_EQ(coarse_to_fine.check.flipped_faces, 0);
  EXPECT_GT(coarse_to_fine.iterations, one.iterations);
  EXPECT_EQ(coarse_to_fine.coarse_stages_run, static_cast<int>(staged.coarse_stages.size()));
  // A start already within millimetres gets the fine stage only.
  EXPECT_EQ(refine_mesh(truth, b.model.faces, {}, scan, staged).coarse_stages_run, 0);
  EXPECT_LT((coarse_to_fine.displacement - (coarse_to_fine.vertices - start)).norm(), 1e-12);
}

TEST(RefineStages, ConfigStagesOverrideTheTopLevelKeysAndRejectNesting) {
  const nlohmann::json document = {{"arap_weight", 2.0},
                                   {"robust_scale_mm", 7.0},
                                   {"coarse_stages", {{{"arap_weight", 40.0}, {"max_distance_mm", 90.0}}}}};
  const RefineOptions options = parse_refine_options(document, "refine.json");
  ASSERT_EQ(options.coarse_stages.size(), 1u);
  EXPECT_DOUBLE_EQ(options.arap_weight, 2.0);
  EXPECT_DOUBLE_EQ(options.coarse_stages[0].arap_weight, 40.0);
  EXPECT_DOUBLE_EQ(options.coarse_stages[0].max_distance, 0.09);
  EXPECT_DOUBLE_EQ(options.coarse_stages[0].robust_scale, 0.007);  // Inherited from the top level.
  const nlohmann::json nested = {{"coarse_stages", {{{"coarse_stages", nlohmann::json::array()}}}}};
  try {
    parse_refine_options(nested, "refine.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("refine.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("coarse_stages"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_refine_options({{"coarse_stages", {{{"arap_weight", -1.0}}}}}, "refine.json"), Error);
  EXPECT_THROW(parse_refine_options({{"coarse_stages", 3}}, "refine.json"), Error);
  EXPECT_FALSE(options.extend_without_data);
  EXPECT_TRUE(parse_refine_options({{"extend_without_data", true}}, "refine.json").extend_without_data);
  EXPECT_THROW(parse_refine_options({{"extend_without_data", 1}}, "refine.json"), Error);
  EXPECT_THROW(parse_refine_options({{"coarse_stages", {{{"extend_without_data", true}}}}}, "refine.json"), Error);
  EXPECT_TRUE(shipped_personal_shape_options().extend_without_data);
}

}  // namespace
}  // namespace varen::registration

// Noise-free scans sampled on the posed tube model with known parameters: the prototype fit must
// recover the vertices to under a millimetre (the scan is exact, so only the priors' pull and
// the solver's tolerance remain); tracking must stay within the issue's bounds.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "tube_model.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/registration/prototype_fit.h"
#include "varen/registration/rigid_alignment.h"
#include "varen/registration/tracking.h"

namespace varen::registration {
namespace {

using nlohmann::json;

model::Params truth_params(const model::BodyModel& model) {
  model::Params p = model::Params::zero(model);
  p.global_orient = Eigen::Vector3d(0.1, 0.25, -0.15);
  p.transl = Eigen::Vector3d(0.2, 0.05, -0.1);
  p.body_pose << 0.05, 0.2, -0.1,  // Tail1
      0.0, -0.1, 0.15,             // Spine
      0.1, 0.05, 0.25,             // Neck
      -0.1, 0.2, 0.1;              // Head
  p.betas = Eigen::Vector3d(0.6, -0.8, 0.5);
  return p;
}

model::PointCloud scan_of(const model::BodyModel& model, const model::Params& params, int count) {
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(model, params).vertices;
  mesh.faces = model.faces;
  return cleaning::sample_mesh_surface(mesh, count, 11);
}

Landmarks landmarks_of(const model::BodyModel& model, const model::Params& params) {
  const Eigen::MatrixX3d v = model::evaluate(model, params).vertices;
  Landmarks marks;
  for (const auto& [name, id] : model.landmarks) marks[name] = v.row(id).transpose();
  return marks;
}

double mean_vertex_error(const model::BodyModel& model, const model::Params& a, const model::Params& b) {
  return (model::evaluate(model, a).vertices - model::evaluate(model, b).vertices).rowwise().norm().mean();
}

Schedule test_schedule(const model::BodyModel& model) {
  return parse_schedule(json::parse(R"({
    "pose_prior_epsilon": 0.05, "robust_loss": "cauchy", "robust_scale_mm": 20,
    "stages": [
      {"name": "rigid", "free": ["global_orient", "transl"], "outer_iterations": 3, "max_iterations": 10,
       "max_distance_mm": 100, "weights": {"scan_to_mesh": 1, "mesh_to_scan": 1, "landmarks": 10}},
      {"name": "coarse", "free": ["global_orient", "transl", "body_pose", "betas"], "outer_iterations": 5,
       "max_iterations": 10, "max_distance_mm": 50,
       "weights": {"scan_to_mesh": 1, "mesh_to_scan": 1, "landmarks": 5, "shape_prior": 0.1, "pose_prior": 1}},
      {"name": "fine", "free": ["global_orient", "transl", "body_pose", "betas"], "outer_iterations": 20,
       "max_iterations": 15, "max_distance_mm": 20, "scan_samples": 0,
       "weights": {"scan_to_mesh": 4, "mesh_to_scan": 4, "landmarks": 1, "shape_prior": 1e-5, "pose_prior": 1e-5}}
    ]})"),
                        "test schedule", model);
}

TEST(FitPrototype, RecoversNoiseFreeScanWithLandmarksFromFarAway) {
  const model::BodyModel model = testing::make_tube_model();
  const model::Params truth = truth_params(model);
  const model::PointCloud scan = scan_of(model, truth, 5000);
  // Start 20 degrees and 10 cm off (the rigid initialisation from the landmarks removes most of it).
  model::Params start = model::Params::zero(model);
  start.global_orient = truth.global_orient + Eigen::Vector3d(0.0, 20.0 * M_PI / 180.0, 0.0);
  start.transl = truth.transl + Eigen::Vector3d(0.1, 0.0, 0.0);
  FitOptions options;
  options.threads = 1;
  const FitResult fit = fit_prototype(model, scan, landmarks_of(model, truth), test_schedule(model), options, &start);
  EXPECT_LT(mean_vertex_error(model, fit.params, truth), 1e-3);
  EXPECT_LT(fit.metrics.scan_to_mesh.mean, 1.0);
  ASSERT_EQ(fit.stages.size(), 3u);
  EXPECT_LE(fit.stages.back().final_cost, fit.stages.back().initial_cost);
}

// A killed and resumed run must give bit-identical params at the same thread count.
// Ceres sums the data costs in one order whatever the thread count, and every cost is evaluated
// the same way on any thread, so 1 and 2 threads agree to the last bit too.
TEST(FitPrototype, ParamsAreBitIdenticalAcrossRunsAndThreadCounts) {
  const model::BodyModel model = testing::make_tube_model();
  const model::Params truth = truth_params(model);
  const model::PointCloud scan = scan_of(model, truth, 4000);
  const Landmarks marks = landmarks_of(model, truth);
  const Schedule schedule = test_schedule(model);
  auto params_with = [&](int threads) {
    FitOptions options;
    options.threads = threads;
    options.compute_metrics = false;
    const model::Params p = fit_prototype(model, scan, marks, schedule, options).params;
    std::vector<double> all(p.global_orient.data(), p.global_orient.data() + 3);
    all.insert(all.end(), p.transl.data(), p.transl.data() + 3);
    for (Eigen::Index j = 0; j < p.body_pose.rows(); ++j)
      for (int k = 0; k < 3; ++k) all.push_back(p.body_pose(j, k));
    all.insert(all.end(), p.betas.data(), p.betas.data() + p.betas.size());
    return all;
  };
  const std::vector<double> first = params_with(2);
  ASSERT_EQ(first.size(), 3u + 3u + 4u * 3u + 3u);
  // operator== on doubles: exact equality, which is the requirement.
  EXPECT_EQ(params_with(2), first);
  EXPECT_EQ(params_with(1), first);
}

TEST(RigidSearch, FindsARolledAndTurnedBodyWithoutLandmarks) {
  const model::BodyModel model = testing::make_tube_model();
  model::Params truth = truth_params(model);
  // Upside down (rolled 180 degrees about the body axis), turned 100 degrees and moved 1 m away.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(100.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                            Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::AngleAxisd rotation(R);
  truth.global_orient = rotation.angle() * rotation.axis();
  truth.transl = Eigen::Vector3d(1.0, 0.2, -0.5);
  const model::PointCloud scan = scan_of(model, truth, 3000);
  model::Params start = truth;
  start.global_orient.setZero();
  start.transl.setZero();
  // Both the search without the current placement and the one that also tries it land upright
  // (the rolled candidate is off by the cross-section's asymmetry, ~7 cm, and 180 degrees) and
  // within a coarse start's accuracy: point-to-point ICP slides slowly along a tube.
  auto angle_to_truth_deg = [&](const model::Params& p) {
    const Eigen::AngleAxisd a(p.global_orient.norm(), p.global_orient.normalized());
    return Eigen::AngleAxisd(a.toRotationMatrix().transpose() * R).angle() * 180.0 / M_PI;
  };
  for (const model::Params& found : {align_principal_axes(model, start, scan), place_rigidly(model, start, scan, {})}) {
    EXPECT_LT(angle_to_truth_deg(found), 10.0);  // The other candidates are 90 and 180 degrees off.
    EXPECT_LT(mean_vertex_error(model, found, truth), 0.02);
  }
  // A placement already right is kept.
  EXPECT_LT(mean_vertex_error(model, place_rigidly(model, truth, scan, {}), truth), 1e-3);
}

TEST(FitPrototype, UnknownLandmarkNameIsAnError) {
  const model::BodyModel model = testing::make_tube_model();
  const model::PointCloud scan = scan_of(model, model::Params::zero(model), 500);
  EXPECT_THROW(fit_prototype(model, scan, {{"horn_tip", Eigen::Vector3d::Zero()}}, test_schedule(model)), Error);
}

TEST(TrackSequence, FollowsAMovingTubeWithShapeFixed) {
  const model::BodyModel model = testing::make_tube_model();
  model::Params prototype = truth_params(model);
  std::vector<model::Params> truths;
  std::vector<model::PointCloud> frames;
  for (int f = 0; f < 4; ++f) {
    model::Params p = prototype;
    p.body_pose.row(2) += Eigen::RowVector3d(0.0, 0.0, 0.06 * (f + 1));  // The neck nods.
    p.body_pose.row(0) += Eigen::RowVector3d(0.0, 0.05 * (f + 1), 0.0);  // The tail swings.
    p.transl += Eigen::Vector3d(0.02, 0.01, 0.01) * (f + 1);             // Drifting.
    truths.push_back(p);
    frames.push_back(scan_of(model, p, 2500));
  }
  const Schedule schedule = parse_schedule(json::parse(R"({
    "stages": [{"name": "pose", "free": ["global_orient", "transl", "body_pose", "betas"], "outer_iterations": 20,
                "max_iterations": 10, "max_distance_mm": 60,
                "weights": {"scan_to_mesh": 4, "mesh_to_scan": 4, "pose_prior": 1e-4}}]})"),
                                           "tracking", model);
  FitOptions options;
  options.threads = 1;
  std::vector<FitResult> results;
  track_sequence(model, frames.size(), prototype, schedule, options, [&](const SequenceFrame& frame) {
    EXPECT_EQ(frame.placed_rigidly(), frame.index() == 0);
    results.push_back(frame.fit(frames[frame.index()], {}));
    return std::optional<model::Params>(results.back().params);
  });
  ASSERT_EQ(results.size(), frames.size());
  // The issue's tracking bounds: mean vertex error <= 6 mm over the sequence, no frame above 15 mm.
  double sum = 0.0;
  for (size_t f = 0; f < frames.size(); ++f) {
    const double error = mean_vertex_error(model, results[f].params, truths[f]);
    sum += error;
    EXPECT_LT(error, 15e-3) << "frame " << f;
    EXPECT_EQ(results[f].params.betas, prototype.betas) << "the shape stays the prototype's";
  }
  EXPECT_LE(sum / static_cast<double>(frames.size()), 6e-3);
}

TEST(TrackFrame, AStageStopsUpdatingOnceNoVertexMovesMoreThanItsTolerance) {
  const model::BodyModel model = testing::make_tube_model();
  const model::Params start = truth_params(model);
  model::Params moved = start;
  moved.body_pose.row(2) += Eigen::RowVector3d(0.0, 0.0, 0.06);  // The neck nods by 3.4 degrees.
  moved.transl += Eigen::Vector3d(0.01, 0.0, 0.005);
  const char* stages = R"({"stages": [{"name": "pose", "free": ["global_orient", "transl", "body_pose"],
      "outer_iterations": 12, "max_iterations": 10, "max_distance_mm": 60,
      "scan_to_mesh_point_to_plane": true, "TOLERANCE"
      "weights": {"scan_to_mesh": 4, "mesh_to_scan": 4, "pose_prior": 1e-4}}]})";
  const auto schedule = [&](const std::string& tolerance) {
    std::string text = stages;
    text.replace(text.find("\"TOLERANCE\""), 11, tolerance);
    return parse_schedule(json::parse(text), "tracking", model);
  };
  const Schedule every = schedule(""), settled = schedule("\"tolerance_mm\": 0.05,");
  ASSERT_DOUBLE_EQ(settled.stages[0].tolerance, 5e-5);
  FitOptions options;
  options.threads = 1;
  const model::PointCloud still_scan = scan_of(model, start, 2500), moved_scan = scan_of(model, moved, 2500);
  const FitResult all = track_frame(model, moved_scan, {}, start, every, options);
  const FitResult moved_fit = track_frame(model, moved_scan, {}, start, settled, options);
  const FitResult still_fit = track_frame(model, still_scan, {}, start, settled, options);
  EXPECT_EQ(all.stages[0].updates, 12);
  // A frame where the body stands still settles at once; one that moved takes more updates, and
  // ends where every update would have taken it.
  EXPECT_LE(still_fit.stages[0].updates, 2);
  EXPECT_GT(moved_fit.stages[0].updates, still_fit.stages[0].updates);
  EXPECT_LT(moved_fit.stages[0].updates, 12);
  EXPECT_LT(mean_vertex_error(model, moved_fit.params, moved), 2e-3)
      << "every update: " << mean_vertex_error(model, all.params, moved) << " m, still frame "
      << still_fit.stages[0].updates << " updates, moved frame " << moved_fit.stages[0].updates;
  EXPECT_LT(mean_vertex_error(model, moved_fit.params, all.params), 1e-4);
}

// The loop's bookkeeping without fitting: a failed frame (nullopt) leaves the next one starting
// where it would have, and known params (an earlier run's outputs) count as tracked.
TEST(TrackSequence, NextFrameStartsFromTheLastTrackedOneAndIsPlacedRigidlyUntilOneIs) {
  const model::BodyModel model = testing::make_tube_model();
  const model::Params prototype = truth_params(model);
  model::Params known = prototype;
  known.transl.x() += 1.0;
  std::vector<bool> placed_rigidly;
  track_sequence(model, 5, prototype, test_schedule(model), {}, [&](const SequenceFrame& frame) {
    placed_rigidly.push_back(frame.placed_rigidly());
    return frame.index() == 2 ? std::optional<model::Params>(known) : std::nullopt;
  });
  EXPECT_EQ(placed_rigidly, (std::vector<bool>{true, true, true, false, false}));
}

TEST(TrackSequence, AnExceptionOfTheVisitorEndsTheLoop) {
  const model::BodyModel model = testing::make_tube_model();
  size_t visited = 0;
  EXPECT_THROW(track_sequence(model, 3, truth_params(model), test_schedule(model), {},
                              [&](const SequenceFrame&) -> std::optional<model::Params> {
                                ++visited;
                                throw Error("frame_000000.ply: the scan has no points");
                              }),
               Error);
  EXPECT_EQ(visited, 1u);
}

}  // namespace
}  // namespace varen::registration

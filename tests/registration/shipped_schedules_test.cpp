// The shipped schedules (share/configs/prototype.json, tracking.json) on the default horse:
// landmarks that an annotator put a few centimetres off the model's own landmark vertices (a hoof
// tip, a buttock point clicked where this horse has it) help the fit into place but do not bend
// the fitted body onto themselves; the scan decides the surface.

#include <gtest/gtest.h>

#include <optional>
#include <random>

#include "support/default_horse.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/registration/prototype_fit.h"
#include "varen/registration/schedule.h"
#include "varen/registration/tracking.h"

namespace varen::registration {
namespace {

model::Params striding_pose(const model::BodyModel& model, double phase) {
  model::Params p = model::Params::zero(model);
  p.global_orient = Eigen::Vector3d(0.0, 0.1 * phase, 0.0);
  p.transl = Eigen::Vector3d(0.05 * phase, 0.0, 0.0);
  const auto swing = [&](const char* joint, double z) {
    p.body_pose.row(model.joint_index(joint) - 1) = Eigen::RowVector3d(0.0, 0.0, z);
  };
  swing("LFLeg2", 0.25 * phase);
  swing("RBLeg2", -0.2 * phase);
  swing("Neck", 0.15 * phase);
  return p;
}

double mean_vertex_distance(const model::BodyModel& model, const model::Params& a, const model::Params& b) {
  return (model::evaluate(model, a).vertices - model::evaluate(model, b).vertices).rowwise().norm().mean();
}

model::PointCloud scan_of(const model::BodyModel& model, const Eigen::MatrixX3d& vertices) {
  model::TriangleMesh mesh;
  mesh.vertices = vertices;
  mesh.faces = model.faces;
  return cleaning::sample_mesh_surface(mesh, 20000, 5);
}

// The model's landmark vertices at `vertices`, each moved by `offset` metres in its own random
// direction.
Landmarks landmarks_at(const model::BodyModel& model, const Eigen::MatrixX3d& vertices, double offset) {
  Landmarks marks;
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  for (const auto& [name, vertex] : model.landmarks) {
    const Eigen::Vector3d direction = Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
    marks[name] = vertices.row(vertex).transpose() + offset * direction;
  }
  return marks;
}

// A frame at striding_pose(phase) of the default horse, tracked from striding_pose(0).
struct StridingFrame {
  const model::BodyModel& model = testing::built_default_horse();
  model::Params previous, truth;
  Eigen::MatrixX3d vertices;
  model::PointCloud scan;

  explicit StridingFrame(double phase)
      : previous(striding_pose(model, 0.0)),
        truth(striding_pose(model, phase)),
        vertices(model::evaluate(model, truth).vertices),
        scan(scan_of(model, vertices)) {}

  // Mean vertex distance (m) of the frame tracked with the shipped schedule to the truth.
  double tracked_error(const Landmarks& landmarks) const {
    const Schedule schedule = read_schedule(shipped_schedule_path("tracking"), model);
    FitOptions options;
    options.threads = 2;
    return mean_vertex_distance(model, track_frame(model, scan, landmarks, previous, schedule, options).params, truth);
  }
};

TEST(ShippedTracking, LandmarksCentimetresOffTheModelsOwnPointsDoNotBendTheFit) {
  const StridingFrame frame(1.0);
  const double without = frame.tracked_error({});
  const double exact = frame.tracked_error(landmarks_at(frame.model, frame.vertices, 0.0));
  const double offset = frame.tracked_error(landmarks_at(frame.model, frame.vertices, 0.04));
  EXPECT_LT(without, 2e-3);
  EXPECT_LT(exact, without + 0.2e-3);
  EXPECT_LT(offset, without + 1e-3) << "without landmarks " << without << " m, exact " << exact << " m, 40 mm off "
                                    << offset << " m";
}

TEST(ShippedTracking, LandmarksStillBringAFrameFarFromTheLastIntoPlace) {
  // The body turned, the foreleg swung by 43 degrees and the neck by 26 since the last frame.
  const StridingFrame frame(3.0);
  const double without = frame.tracked_error({});
  const double with_landmarks = frame.tracked_error(landmarks_at(frame.model, frame.vertices, 0.0));
  EXPECT_GT(without, 5e-3);
  EXPECT_LT(with_landmarks, 1e-3) << "without landmarks " << without << " m";
}

// Tracks one frame whose scan is `truth` from `previous` with `schedule` (track_sequence: the
// first frame, placed rigidly) and returns the mean vertex distance (m) to the truth.
double tracked_sequence_error(const model::BodyModel& model, const model::Params& previous, const model::Params& truth,
                              const Schedule& schedule) {
  const model::PointCloud scan = scan_of(model, model::evaluate(model, truth).vertices);
  FitOptions options;
  options.threads = 2;
  double error = 0.0;
  track_sequence(model, 1, previous, schedule, options,
                 [&](const SequenceFrame& frame) -> std::optional<model::Params> {
                   const FitResult result = frame.fit(scan, {});
                   error = mean_vertex_distance(model, result.params, truth);
                   return result.params;
                 });
  return error;
}

TEST(ShippedTracking, ALegThatSwungFarSinceTheLastFrameIsFoundAgainByARestart) {
  const model::BodyModel& model = testing::built_default_horse();
  // In the last frame the foreleg reached back under the body; since, it swung forward by 75
  // degrees, its hoof most of a metre from where it was: beyond the reach of the wide stage's
  // correspondences, which hold it on the other foreleg's points.
  model::Params previous = striding_pose(model, 0.0);
  previous.body_pose(model.joint_index("LFLeg1") - 1, 2) -= 0.7;
  model::Params truth = striding_pose(model, 0.0);
  truth.body_pose(model.joint_index("LFLeg1") - 1, 2) += 0.6;
  const Schedule schedule = read_schedule(shipped_schedule_path("tracking"), model);
  ASSERT_GT(schedule.limb_restarts.trigger, 0.0);
  Schedule without = schedule;
  without.limb_restarts.trigger = 0.0;
  const double restarted = tracked_sequence_error(model, previous, truth, schedule);
  const double stuck = tracked_sequence_error(model, previous, truth, without);
  EXPECT_GT(stuck, 5e-3);
  EXPECT_LT(restarted, 1e-3) << "without restarts " << stuck << " m";
}

TEST(ShippedPrototype, LandmarksCentimetresOffTheModelsOwnPointsDoNotBendTheFit) {
  const model::BodyModel& model = testing::built_default_horse();
  model::Params truth = striding_pose(model, 0.5);
  truth.betas.head(3) << 1.0, -0.8, 0.6;
  const Eigen::MatrixX3d vertices = model::evaluate(model, truth).vertices;
  const model::PointCloud scan = scan_of(model, vertices);
  const Schedule schedule = read_schedule(shipped_schedule_path("prototype"), model);
  FitOptions options;
  options.threads = 2;
  const auto error_with = [&](const Landmarks& landmarks) {
    return mean_vertex_distance(model, fit_prototype(model, scan, landmarks, schedule, options).params, truth);
  };
  const double exact = error_with(landmarks_at(model, vertices, 0.0));
  const double offset = error_with(landmarks_at(model, vertices, 0.04));
  EXPECT_LT(exact, 3e-3);
  EXPECT_LT(offset, exact + 1e-3) << "exact landmarks " << exact << " m, 40 mm off " << offset << " m";
}

}  // namespace
}  // namespace varen::registration

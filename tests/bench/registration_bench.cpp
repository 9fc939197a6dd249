// Registration speed on the default horse model (build/share/models/horse-default/model.npz,
// made by tools/setup.sh) with 20000-point scans sampled from its posed surface, 2 Ceres threads,
// the shipped schedules. Targets: one tracking frame <= 1.5 s, a prototype fit <= 15 s.
// Each benchmark also reports the mean vertex error against the known parameters (ears and tail
// left out, share/configs/vertex_error.json) so a faster schedule that got worse shows. Wall time
// is the target's measure; process CPU time says how much a loaded machine inflated it.
// Results: docs/BENCHMARKS.md "Registration".
#include <benchmark/benchmark.h>

#include "varen/cleaning/surface_sampling.h"
#include "varen/model/io/model_files.h"
#include "varen/registration/correspondences.h"
#include "varen/registration/prototype_fit.h"
#include "varen/registration/tracking.h"
#include "varen/registration/vertex_error.h"

namespace {

using namespace varen;

const model::BodyModel& horse() {
  static const model::BodyModel m =
      model::load_model(std::string(VAREN_BINARY_DIR) + "/share/models/horse-default/model.npz");
  return m;
}

// A walking-like pose: a front leg lifted, the neck lowered, the whole horse turned and moved.
model::Params truth_params() {
  const model::BodyModel& m = horse();
  model::Params p = model::Params::zero(m);
  p.betas = Eigen::VectorXd::LinSpaced(m.num_betas(), 1.0, -1.0);
  p.global_orient = Eigen::Vector3d(0.0, 0.6, 0.0);
  p.transl = Eigen::Vector3d(0.3, 0.0, -0.2);
  auto set = [&](const std::string& joint, const Eigen::RowVector3d& value) {
    for (int j = 1; j < m.num_joints(); ++j)
      if (m.joint_names[static_cast<size_t>(j)] == joint) p.body_pose.row(j - 1) = value;
  };
  set("LFLeg2", {0.0, 0.0, 0.3});
  set("LFLeg3", {0.0, 0.0, -0.6});
  set("Neck", {0.0, 0.0, -0.15});
  return p;
}

model::PointCloud scan_of(const model::Params& params) {
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(horse(), params).vertices;
  mesh.faces = horse().faces;
  return cleaning::sample_mesh_surface(mesh, 20000, 7);
}

void report_error(benchmark::State& state, const model::Params& fitted, const model::Params& truth) {
  static const registration::VertexErrorConfig config =
      registration::read_vertex_error_config(registration::shipped_vertex_error_config_path(), horse());
  state.counters["vertex_error_mm"] =
      registration::vertex_error(horse(), fitted, model::evaluate(horse(), truth).vertices, config).mean;
}

void BM_TrackFrame(benchmark::State& state) {
  const model::Params truth = truth_params();
  const model::PointCloud scan = scan_of(truth);
  // The previous frame: every joint 0.02 rad and the horse 1.4 cm off.
  model::Params previous = truth;
  previous.body_pose.array() += 0.02;
  previous.transl += Eigen::Vector3d(0.01, 0.0, 0.01);
  const registration::Schedule schedule =
      registration::read_schedule(registration::shipped_schedule_path("tracking"), horse());
  registration::FitOptions options;
  options.threads = 2;
  registration::FitResult result;
  for (auto _ : state) {
    // Frame 0 is the known previous frame, so frame 1 is tracked from it as in a running sequence.
    registration::track_sequence(horse(), 2, previous, schedule, options,
                                 [&](const registration::SequenceFrame& frame) {
                                   if (frame.index() == 0) return std::optional<model::Params>(previous);
                                   result = frame.fit(scan, {});
                                   return std::optional<model::Params>(result.params);
                                 });
    benchmark::DoNotOptimize(result);
  }
  report_error(state, result.params, truth);
}
BENCHMARK(BM_TrackFrame)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime()->MeasureProcessCPUTime();

void BM_FitPrototype(benchmark::State& state) {
  const model::Params truth = truth_params();
  const model::PointCloud scan = scan_of(truth);
  registration::Landmarks landmarks;
  const Eigen::MatrixX3d posed = model::evaluate(horse(), truth).vertices;
  for (const auto& [name, vertex] : horse().landmarks) landmarks[name] = posed.row(vertex).transpose();
  const registration::Schedule schedule =
      registration::read_schedule(registration::shipped_schedule_path("prototype"), horse());
  registration::FitOptions options;
  options.threads = 2;
  registration::FitResult result;
  for (auto _ : state) {
    result = registration::fit_prototype(horse(), scan, landmarks, schedule, options);
    benchmark::DoNotOptimize(result);
  }
  report_error(state, result.params, truth);
}
BENCHMARK(BM_FitPrototype)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime()->MeasureProcessCPUTime();

void BM_ClosestSurfacePointsFullResolution(benchmark::State& state) {
  const model::Params truth = truth_params();
  const model::PointCloud scan = scan_of(truth);
  const Eigen::MatrixX3d vertices = model::evaluate(horse(), truth).vertices;
  for (auto _ : state)
    benchmark::DoNotOptimize(registration::closest_surface_points(vertices, horse().faces, scan.points));
}
BENCHMARK(BM_ClosestSurfacePointsFullResolution)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

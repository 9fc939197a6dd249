// Body model forward evaluation and Jacobian on a random model of VAREN's size (one thread).
// Targets: forward with muscles <= 2.5 ms, without <= 1 ms, low resolution <= 0.8 ms,
// forward + Jacobian of all vertices w.r.t. all 156 parameters <= 40 ms. Results: docs/BENCHMARKS.md.
#include <benchmark/benchmark.h>

#include "support/test_models.h"
#include "varen/model/evaluate.h"

namespace {

using varen::model::BodyModel;
using varen::model::EvaluateOptions;
using varen::model::PoseCorrectives;
using varen::model::Resolution;

const BodyModel& model() {
  static const BodyModel m = varen::testing::make_random_model(varen::testing::RandomModelSpec::varen_sized());
  return m;
}

EvaluateOptions options(PoseCorrectives correctives, Resolution resolution = Resolution::Full) {
  EvaluateOptions o;
  o.correctives = correctives;
  o.resolution = resolution;
  return o;
}

void forward(benchmark::State& state, EvaluateOptions o) {
  const varen::model::Params params = varen::testing::make_random_params(model(), 1);
  for (auto _ : state) benchmark::DoNotOptimize(varen::model::evaluate(model(), params, o));
}

void forward_with_jacobian(benchmark::State& state, EvaluateOptions o) {
  const varen::model::Params params = varen::testing::make_random_params(model(), 1);
  varen::model::ModelJacobian jacobian;
  for (auto _ : state) {
    benchmark::DoNotOptimize(varen::model::evaluate_with_jacobian(model(), params, o, jacobian));
    benchmark::DoNotOptimize(jacobian.vertices.data());
  }
  state.counters["parameters"] = jacobian.layout.size();
}

// Reference, not a target: one read of every decoder entry, the least memory traffic any
// evaluation with the muscle deformer needs (31500 x 150 doubles = 38 MB for VAREN's size).
void decoder_read_reference(benchmark::State& state) {
  for (auto _ : state) {
    double sum = 0.0;
    for (const Eigen::MatrixXd& decoder : model().muscles->decoders) sum += decoder.sum();
    benchmark::DoNotOptimize(sum);
  }
}

// Reference, not a target: one write of every entry of the full Jacobian (3V x 156 doubles = 52 MB),
// the least memory traffic forward_with_jacobian/*_all_vertices needs.
void jacobian_write_reference(benchmark::State& state) {
  varen::model::RowMatrixXd jacobian(3 * model().num_vertices(), varen::model::ParameterLayout::of(model()).size());
  for (auto _ : state) {
    jacobian.setConstant(1.0);
    benchmark::DoNotOptimize(jacobian.data());
  }
}

EvaluateOptions landmark_subset() {
  EvaluateOptions o = options(PoseCorrectives::Muscles);
  for (int v = 0; v < model().num_vertices(); v += 13873 / 500) o.vertex_subset.push_back(v);
  return o;
}

BENCHMARK_CAPTURE(forward, muscles, options(PoseCorrectives::Muscles))->Unit(benchmark::kMillisecond);
BENCHMARK(decoder_read_reference)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward, no_correctives, options(PoseCorrectives::None))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward, low_res_no_correctives, options(PoseCorrectives::None, Resolution::Low))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward, low_res_muscles, options(PoseCorrectives::Muscles, Resolution::Low))
    ->Unit(benchmark::kMillisecond);
BENCHMARK(jacobian_write_reference)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward_with_jacobian, muscles_all_vertices, options(PoseCorrectives::Muscles))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward_with_jacobian, no_correctives_all_vertices, options(PoseCorrectives::None))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forward_with_jacobian, muscles_500_vertex_subset, landmark_subset())->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

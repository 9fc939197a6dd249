// Speed of clean_scan and postclean_scan on a simulated raw frame of about 200k points: the
// capture simulator scanning a 14k-vertex capsule horse (the VAREN joint tree and vertex count)
// in its lift-front pose with floor, handler and lead rope. Targets (docs/BENCHMARKS.md,
// "Cleaning"): clean_scan <= 0.5 s and postclean <= 0.3 s at 2 threads.
// Run: build/tests/bench/cleaning_simulated_bench

#include <benchmark/benchmark.h>

#include "support/capsule_horse_model.h"
#include "support/cleaning_accuracy.h"

namespace varen::cleaning {
namespace {

struct Frame {
  model::BodyModel model = testing::make_capsule_horse_model(16);
  testing::SimulatedFrame frame;
  model::PointCloud cleaned;  // What clean_scan kept, before resampling: the post-cleaning's input.
};

const Frame& frame() {
  static const Frame f = [] {
    Frame result;
    testing::SimulatedFrameSpec spec;
    spec.motions = {"lift-front"};
    spec.sequences = 1;
    spec.frames_per_sequence = 1;
    spec.phase_offset = 0.5;
    spec.points_per_frame = 200000;
    spec.seed = 3;
    result.frame =
        std::move(testing::simulate_frames(result.model, tools::read_motions(tools::default_motions_path()), spec)[0]);
    CleanOptions options;
    options.threads = 2;
    std::vector<int> raw_index;
    result.cleaned =
        testing::raw_subset(result.frame, testing::kept_by_cleaning(clean_scan(result.frame.raw, options)), raw_index);
    return result;
  }();
  return f;
}

void BM_CleanSimulatedFrame(benchmark::State& state) {
  const model::PointCloud& raw = frame().frame.raw;  // Simulated before the timing starts.
  CleanOptions options;
  options.threads = static_cast<int>(state.range(0));
  int kept = 0;
  for (auto _ : state) kept = clean_scan(raw, options).horse_points;
  state.counters["raw_points"] = static_cast<double>(raw.size());
  state.counters["horse_points"] = kept;
}
BENCHMARK(BM_CleanSimulatedFrame)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

void BM_PostcleanSimulatedFrame(benchmark::State& state) {
  PostcleanOptions options = read_postclean_config(default_postclean_config_path());
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(postclean_scan(frame().cleaned, frame().frame.horse, frame().model, options).max_distance);
  state.counters["points"] = static_cast<double>(frame().cleaned.size());
  state.counters["faces"] = static_cast<double>(frame().frame.horse.num_faces());
}
BENCHMARK(BM_PostcleanSimulatedFrame)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The whole raw frame (floor, handler and all): the boxes test every point, the distances only
// those kept.
void BM_PostcleanRawFrame(benchmark::State& state) {
  PostcleanOptions options = read_postclean_config(default_postclean_config_path());
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        postclean_scan(frame().frame.raw, frame().frame.horse, frame().model, options).max_distance);
  state.counters["points"] = static_cast<double>(frame().frame.raw.size());
}
BENCHMARK(BM_PostcleanRawFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
}  // namespace varen::cleaning

BENCHMARK_MAIN();

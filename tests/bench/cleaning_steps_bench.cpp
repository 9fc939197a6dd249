// Speed of each cleaning step on an analytic 200k-point frame (floor, horse-like body on four
// legs, handler joined by a rope). Run: build/tests/bench/cleaning_steps_bench
// The frame-level target (docs/BENCHMARKS.md, "Cleaning") is BM_CleanScan at 2 threads.

#include <benchmark/benchmark.h>

#include "support/cleaning_scenes.h"
#include "varen/cleaning/clean_scan.h"
#include "varen/cleaning/point_selection.h"

namespace varen::cleaning {
namespace {

const model::PointCloud& frame() {
  static const model::PointCloud cloud = [] {
    testing::TaggedScene scene;
    scene.rectangle("floor", Eigen::Vector3d(-2, 0, -1.5), Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(4, 0, 0), 0.0134,
                    0.001);
    scene.capsule("horse", Eigen::Vector3d(-0.6, 1.2, 0), Eigen::Vector3d(0.6, 1.2, 0), 0.3, 0.0066, 0.0015);
    for (double x : {-0.5, 0.5})
      for (double z : {-0.15, 0.15})
        scene.cylinder("horse", Eigen::Vector3d(x, 0.0, z), Eigen::Vector3d(x, 0.95, z), 0.035, 0.0066, 0.0015);
    scene.capsule("handler", Eigen::Vector3d(1.85, 0.16, 0.3), Eigen::Vector3d(1.85, 1.6, 0.3), 0.15, 0.0066, 0.0015);
    scene.cylinder("rope", Eigen::Vector3d(0.905, 1.15, 0.05), Eigen::Vector3d(1.72, 1.1, 0.27), 0.01, 0.004, 0.0005);
    return scene.cloud();
  }();
  return cloud;
}

// The intermediate clouds each step sees in clean_scan.
struct Stages {
  model::PointCloud above_floor, horse_cluster, horse, cleaned;
  Stages() {
    const model::PointCloud& raw = frame();
    above_floor = select_points(raw, remove_floor(raw).kept);
    horse_cluster = select_points(above_floor, cluster_points(above_floor).kept);
    horse = select_points(horse_cluster, remove_handler(horse_cluster, {}, nullptr, 2).kept);
    cleaned = select_points(horse, remove_statistical_outliers(horse).kept);
  }
};

const Stages& stages() {
  static const Stages s;
  return s;
}

void BM_Floor(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(remove_floor(frame()).kept.size());
  state.counters["points"] = static_cast<double>(frame().size());
}

void BM_Clusters(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(cluster_points(stages().above_floor).kept.size());
  state.counters["points"] = static_cast<double>(stages().above_floor.size());
}

void BM_Handler(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(remove_handler(stages().horse_cluster, {}, nullptr, threads).kept.size());
  state.counters["points"] = static_cast<double>(stages().horse_cluster.size());
}

void BM_Outliers(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(remove_statistical_outliers(stages().horse).kept.size());
  state.counters["points"] = static_cast<double>(stages().horse.size());
}

void BM_Resample(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(resample_evenly(stages().cleaned).kept.size());
}

void BM_Normals(benchmark::State& state) {
  const model::PointCloud points = select_points(stages().cleaned, resample_evenly(stages().cleaned).kept);
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(estimate_normals(points, points, {}, threads).rows());
}

void BM_CleanScan(benchmark::State& state) {
  CleanOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(clean_scan(frame(), options).cloud.size());
  state.counters["points"] = static_cast<double>(frame().size());
}

BENCHMARK(BM_Floor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Clusters)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Handler)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Outliers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Resample)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Normals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CleanScan)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace varen::cleaning

int main(int argc, char** argv) {
  // Build the frame and its stages before timing anything.
  varen::cleaning::stages();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}

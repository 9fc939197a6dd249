// Surface distance across topologies, and the foreign benchmark's table when a run is given.
//
// The table test measures a `varen register` output against foreign ground truth; it runs only
// when VAREN_FOREIGN_RUN (the register output) and VAREN_FOREIGN_TRUTH (DATASET/ground-truth)
// are set, as tools/foreign-benchmark.sh does, and writes VAREN_FOREIGN_TABLE (CSV) when set.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "support/surface_distance.h"
#include "tools/foreign_horse_fixture.h"
#include "varen/model/mesh_io.h"

namespace varen::testing {
namespace {

namespace fs = std::filesystem;

TEST(SurfaceDistance, IsZeroOnItselfAndTheShiftForAShiftedCopy) {
  const model::TriangleMesh& mesh = small_foreign_horse().rest;
  const TwoWayDistance same = two_way_surface_distance(mesh, mesh, 3000);
  EXPECT_LT(same.registration_to_truth.max_mm, 1e-6);
  EXPECT_LT(same.truth_to_registration.max_mm, 1e-6);
  model::TriangleMesh shifted = mesh;
  shifted.vertices.col(1).array() += 0.004;
  const TwoWayDistance moved = two_way_surface_distance(shifted, mesh, 3000);
  // Point to triangle, not point to point: below the 4 mm shift where the surface is not level.
  for (const SurfaceDistance& d : {moved.registration_to_truth, moved.truth_to_registration}) {
    EXPECT_GT(d.mean_mm, 1.5);
    EXPECT_LE(d.max_mm, 4.0 + 1e-6);
  }
}

TEST(SurfaceDistance, SamplesCoverTheSurfaceByArea) {
  const model::TriangleMesh& mesh = small_foreign_horse().rest;
  const Eigen::MatrixX3d samples = sample_surface(mesh, 5000);
  EXPECT_LT(points_to_surface(samples, mesh).max_mm, 1e-6);
  // The horse is nearly symmetric (the mane falls to one side): as many samples left as right.
  const double left = static_cast<double>((samples.col(2).array() < 0.0).count());
  EXPECT_NEAR(left / 5000.0, 0.5, 0.05);
}

struct Row {
  std::string horse, frame;
  TwoWayDistance distance;
};

TEST(ForeignBenchmarkTable, MeasuresARegisterRunAgainstForeignTruth) {
  const char* run = std::getenv("VAREN_FOREIGN_RUN");
  const char* truth = std::getenv("VAREN_FOREIGN_TRUTH");
  if (run == nullptr || truth == nullptr) GTEST_SKIP() << "VAREN_FOREIGN_RUN and VAREN_FOREIGN_TRUTH not set";
  std::vector<Row> rows;
  for (const auto& horse : fs::directory_iterator(truth)) {
    if (!horse.is_directory()) continue;
    const std::string name = horse.path().filename().string();
    const fs::path fit = fs::path(run) / name / "prototype" / "model.ply";
    ASSERT_TRUE(fs::exists(fit)) << fit << ": the run has no prototype fit for " << name;
    const model::TriangleMesh registration = model::read_mesh(fit.string());
    const model::TriangleMesh true_mesh = model::read_mesh((horse.path() / "prototype" / "scan.mesh.ply").string());
    rows.push_back({name, "prototype", two_way_surface_distance(registration, true_mesh, 20000)});
  }
  ASSERT_FALSE(rows.empty()) << truth << ": no horses";
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.horse < b.horse; });
  std::ostringstream csv;
  csv << "horse,frame,fit_to_truth_mean_mm,fit_to_truth_p95_mm,truth_to_fit_mean_mm,truth_to_fit_p95_mm\n";
  std::cout << "horse      frame      fit->truth mean  p95     truth->fit mean  p95   (mm)\n";
  for (const Row& row : rows) {
    const SurfaceDistance& a = row.distance.registration_to_truth;
    const SurfaceDistance& b = row.distance.truth_to_registration;
    csv << row.horse << "," << row.frame << "," << a.mean_mm << "," << a.p95_mm << "," << b.mean_mm << "," << b.p95_mm << "\n";
    std::cout << std::fixed << std::setprecision(1) << std::left << std::setw(11) << row.horse << std::setw(11)
              << row.frame << std::right << std::setw(10) << a.mean_mm << std::setw(8) << a.p95_mm << std::setw(14)
              << b.mean_mm << std::setw(8) << b.p95_mm << "\n";
  }
  if (const char* table = std::getenv("VAREN_FOREIGN_TABLE")) std::ofstream(table) << csv.str();
}

}  // namespace
}  // namespace varen::testing

// Surface distance across topologies, and the foreign benchmark's table when a run is given.
//
// The table test measures a `varen register` output against foreign ground truth; it runs only
// when VAREN_FOREIGN_RUN (the register output) and VAREN_FOREIGN_TRUTH (DATASET/ground-truth)
// are set, as tools/scripts/foreign-benchmark.sh does, and writes VAREN_FOREIGN_TABLE (CSV) when set.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "foreign/foreign_horse_fixture.h"
#include "varen/model/io/mesh_io.h"
#include "varen/tools/evaluation/surface_distance.h"

namespace varen::testing {
namespace {

namespace fs = std::filesystem;

std::vector<int> all_vertices(const model::TriangleMesh& mesh) {
  std::vector<int> ids(static_cast<size_t>(mesh.vertices.rows()));
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  return ids;
}

tools::SurfaceDistance foreign_surface_distance(const model::TriangleMesh& registered,
                                                const model::TriangleMesh& truth) {
  return tools::surface_distance(registered, truth, tools::surface_samples(truth), all_vertices(registered));
}

TEST(ForeignSurfaceDistance, IsZeroOnItselfAndAtMostTheShiftForAShiftedCopy) {
  const model::TriangleMesh& mesh = small_foreign_horse().rest;
  const tools::SurfaceDistance same = foreign_surface_distance(mesh, mesh);
  EXPECT_LT(same.to_truth.max, 1e-6);
  EXPECT_LT(same.from_truth.max, 1e-6);
  model::TriangleMesh shifted = mesh;
  shifted.vertices.col(1).array() += 0.004;
  const tools::SurfaceDistance moved = foreign_surface_distance(shifted, mesh);
  // Point to triangle, not point to point: below the 4 mm shift where the surface is not level.
  for (const registration::DistanceStats& d : {moved.to_truth, moved.from_truth}) {
    EXPECT_GT(d.mean, 1.5);
    EXPECT_LE(d.max, 4.0 + 1e-6);
  }
}

struct Row {
  std::string horse, frame;
  tools::SurfaceDistance distance;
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
    rows.push_back({name, "prototype", foreign_surface_distance(registration, true_mesh)});
  }
  ASSERT_FALSE(rows.empty()) << truth << ": no horses";
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.horse < b.horse; });
  std::ostringstream csv;
  csv << "horse,frame,fit_to_truth_mean_mm,fit_to_truth_p95_mm,truth_to_fit_mean_mm,truth_to_fit_p95_mm\n";
  std::cout << "horse      frame      fit->truth mean  p95     truth->fit mean  p95   (mm)\n";
  for (const Row& row : rows) {
    const registration::DistanceStats& a = row.distance.to_truth;
    const registration::DistanceStats& b = row.distance.from_truth;
    csv << row.horse << "," << row.frame << "," << a.mean << "," << a.p95 << "," << b.mean << "," << b.p95 << "\n";
    std::cout << std::fixed << std::setprecision(1) << std::left << std::setw(11) << row.horse << std::setw(11)
              << row.frame << std::right << std::setw(10) << a.mean << std::setw(8) << a.p95 << std::setw(14) << b.mean
              << std::setw(8) << b.p95 << "\n";
  }
  if (const char* table = std::getenv("VAREN_FOREIGN_TABLE")) std::ofstream(table) << csv.str();
}

}  // namespace
}  // namespace varen::testing

// `varen postclean` end to end on a small capsule horse: the model archive, the registration
// mesh and a scan of its vertices plus far points written to disk.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "model/scratch_dir.h"
#include "support/capsule_horse_model.h"
#include "support/cli_run.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"

namespace varen {
namespace {

struct Written {
  testing::ScratchDir dir;
  int horse_points = 0;
  std::string model, registration, scan;
};

// The scan: every registered vertex 5 mm out along x (inside the boxes), then four points 1 m
// beside the horse (a handler) that no box holds.
void write_inputs(Written& w) {
  const model::BodyModel body = testing::make_capsule_horse_model(8);
  w.model = w.dir.file("model.npz");
  model::save_model_npz(body, w.model);
  model::TriangleMesh mesh;
  mesh.vertices = model::evaluate(body, model::Params::zero(body)).vertices;
  mesh.faces = body.faces;
  w.registration = w.dir.file("fit.ply");
  model::write_mesh_ply(w.registration, mesh);
  w.horse_points = mesh.num_vertices();
  model::PointCloud scan;
  scan.points.resize(w.horse_points + 4, 3);
  scan.points.topRows(w.horse_points) = mesh.vertices.rowwise() + Eigen::RowVector3d(0.005, 0, 0);
  for (int k = 0; k < 4; ++k) scan.points.row(w.horse_points + k) = Eigen::RowVector3d(0.2 * k, 1.0, 1.5);
  w.scan = w.dir.file("scan.ply");
  cleaning::write_point_cloud_ply(w.scan, scan);
}

TEST(PostcleanCli, WritesTheKeptPointsAndAReport) {
  Written w;
  write_inputs(w);
  const std::string out = w.dir.file("clean.ply");
  std::string error;
  ASSERT_EQ(testing::run_varen("postclean " + w.scan + " --registration " + w.registration + " --model " + w.model +
                                   " --out " + out + " --threads 2",
                               w.dir.path(), &error),
            0)
      << error;
  EXPECT_EQ(cleaning::read_point_cloud(out, model::Units::Metres).size(), w.horse_points);
  const nlohmann::json report = nlohmann::json::parse(read_file(w.dir.file("clean.postclean.json")));
  EXPECT_EQ(report["input_points"], w.horse_points + 4);
  EXPECT_EQ(report["kept_points"], w.horse_points);
  EXPECT_EQ(report["boxes"].size(), 13u);
  EXPECT_LE(report["max_distance_mm"].get<double>(), 5.0 + 1e-3);
  EXPECT_FALSE(report["flagged"].get<bool>());

  // A threshold below the 5 mm offset flags the frame but still writes it.
  ASSERT_EQ(testing::run_varen("postclean " + w.scan + " --registration " + w.registration + " --model " + w.model +
                                   " --out " + out + " --max-distance 0.001 --report " + w.dir.file("r.json"),
                               w.dir.path(), &error),
            0);
  EXPECT_NE(error.find("flagged"), std::string::npos) << error;
  EXPECT_TRUE(nlohmann::json::parse(read_file(w.dir.file("r.json")))["flagged"].get<bool>());
}

TEST(PostcleanCli, AMeshOfAnotherModelFailsWithOneLineAndNoOutput) {
  Written w;
  write_inputs(w);
  model::TriangleMesh other = model::read_mesh(w.registration);
  other.vertices.conservativeResize(100, 3);
  other.faces.resize(0, 3);
  model::write_mesh_ply(w.dir.file("other.ply"), other);
  const std::string out = w.dir.file("clean.ply");
  std::string error;
  EXPECT_EQ(testing::run_varen("postclean " + w.scan + " --registration " + w.dir.file("other.ply") + " --model " +
                                   w.model + " --out " + out,
                               w.dir.path(), &error),
            1);
  EXPECT_NE(error.find("other.ply: the registration has 100 vertices"), std::string::npos) << error;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(w.dir.file("clean.postclean.json")));
}

}  // namespace
}  // namespace varen

// `varen refine` end to end on the tube model saved as a model file: the outputs (refined PLY with
// displacement_mm, the (V, 3) float32 displacement .npy, metrics JSON with the quality block), and
// one clear error without output for params of another model.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tube_model.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/cleaning/surface_sampling.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/npy.h"
#include "varen/model/io/params_io.h"

namespace varen::registration {
namespace {

namespace fs = std::filesystem;

TEST(RefineCli, WritesMeshDisplacementAndMetricsAndRejectsParamsOfAnotherModel) {
  const fs::path dir = fs::temp_directory_path() / ("varen_refine_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto in = [&](const std::string& name) { return (dir / name).string(); };
  const model::BodyModel tube = testing::make_tube_model();
  model::save_model_npz(tube, in("tube.npz"));
  model::Params params = model::Params::zero(tube);
  params.body_pose.row(1) << 0.0, 0.1, 0.0;
  model::write_params(in("fit.params.json"), params, tube);
  // The scanned surface is the fit's mesh pushed out by 3 mm: the refinement must follow it.
  model::TriangleMesh truth;
  truth.vertices = model::evaluate(tube, params).vertices;
  truth.faces = tube.faces;
  model::PointCloud scan = cleaning::sample_mesh_surface(truth, 20000, 2);
  scan.points += 0.003 * scan.normals;
  cleaning::write_point_cloud_ply(in("scan.ply"), scan);
  write_file_atomically(in("quality.json"), R"({"coverage_radius_mm": 10, "groups": []})");

  const std::string common =
      " --model " + in("tube.npz") + " --quality " + in("quality.json") + " --units m --threads 2";
  const std::string ok = std::string(VAREN_CLI) + " refine " + in("scan.ply") + " --params " + in("fit.params.json") +
                         " --out " + in("out") + common + " > " + in("stdout.txt") + " 2>&1";
  ASSERT_EQ(std::system(ok.c_str()), 0) << read_file(in("stdout.txt"));
  const model::TriangleMesh refined = model::read_mesh(in("out/scan.ply"));
  ASSERT_EQ(refined.num_vertices(), tube.num_vertices());
  ASSERT_TRUE(refined.vertex_properties.count("displacement_mm"));
  // Most vertices moved by about the 3 mm push.
  EXPECT_NEAR(refined.vertex_properties.at("displacement_mm").mean(), 3.0, 0.6);
  const NdArray displacement = parse_npy(read_file(in("out/scan.displacement.npy")));
  EXPECT_EQ(displacement.dtype, DType::Float32);
  EXPECT_EQ(displacement.shape, (std::vector<std::int64_t>{tube.num_vertices(), 3}));
  const nlohmann::json metrics = nlohmann::json::parse(read_file(in("out/scan.metrics.json")));
  EXPECT_LT(metrics["scan_to_mesh_mm"]["mean"].get<double>(),
            0.5 * metrics["model_fit"]["scan_to_mesh_mm"]["mean"].get<double>());
  EXPECT_EQ(metrics["flipped_faces"], 0);
  EXPECT_FALSE(metrics["quality"]["missing_part"].get<bool>());

  nlohmann::json other = nlohmann::json::parse(read_file(in("fit.params.json")));
  other["model"] = "not-the-tube";
  write_file_atomically(in("other.params.json"), other.dump());
  const std::string bad = std::string(VAREN_CLI) + " refine " + in("scan.ply") + " --params " +
                          in("other.params.json") + " --out " + in("bad") + common + " > " + in("stderr.txt") + " 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  const std::string message = read_file(in("stderr.txt"));
  EXPECT_EQ(message.rfind("error: ", 0), 0u) << message;
  EXPECT_NE(message.find("other.params.json"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(in("bad")));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace varen::registration

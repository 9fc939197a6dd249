// `varen eval` and `varen report` end to end: files in, eval.json / eval.csv / report.html out,
// one clear error and no output for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/batch_out_tree.h"
#include "support/capsule_horse_model.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"
#include "varen/tools/geometry/midpoint_subdivision.h"

namespace {

namespace fs = std::filesystem;
using varen::testing::run_varen;

class EvalReportCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    const varen::model::BodyModel horse = varen::testing::make_capsule_horse_model(6);
    model_ = tree_.path("horse.npz");
    varen::model::save_model_npz(horse, model_);
    varen::model::TriangleMesh mesh;
    mesh.vertices = varen::model::evaluate(horse, varen::model::Params::zero(horse)).vertices;
    mesh.faces = horse.faces;
    out_ = tree_.path("out");
    write("horse_a", "walk", "frame_000000", mesh, "ok");
    write("horse_a", "walk", "frame_000001", mesh, "failed");
  }
  void write(const std::string& horse, const std::string& sequence, const std::string& frame,
             const varen::model::TriangleMesh& mesh, const std::string& status) {
    const fs::path dir = fs::path(out_) / horse / "sequences" / sequence / frame;
    fs::create_directories(dir);
    varen::model::write_mesh_ply((dir / "model.ply").string(), mesh);
    varen::write_file_atomically((dir / "metrics.json").string(),
                                 "{\"status\": \"" + status + "\", \"reason\": \"diverged\", \"flags\": []}");
    varen::model::write_mesh_ply((dir / "scan.ply").string(), mesh);
  }

  varen::testing::BatchOutTree tree_;
  std::string model_, out_;
};

TEST_F(EvalReportCommands, EvalWritesJsonAndCsvAndReportUsesThem) {
  const auto eval = run_varen("eval " + out_ + " --model " + model_ + " --threads 1");
  ASSERT_EQ(eval.status, 0) << eval.output;
  EXPECT_NE(eval.output.find("2 frames, 1 ok, 1 failed"), std::string::npos) << eval.output;
  EXPECT_TRUE(fs::is_regular_file(fs::path(out_) / "eval.json"));
  EXPECT_TRUE(fs::is_regular_file(fs::path(out_) / "eval.csv"));
  // With eval.json present the report needs no model: a missing --model file proves it is not read.
  const auto report = run_varen("report " + out_ + " --model /nonexistent.npz --out " + tree_.path("r.html"));
  ASSERT_EQ(report.status, 0) << report.output;
  const std::string html = varen::read_file(tree_.path("r.html"));
  EXPECT_NE(html.find("frame_000001</b> failed: diverged"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
}

TEST_F(EvalReportCommands, EvalWithTruthOfAnotherTopologyWritesSurfaceFieldsAndNoVertexErrors) {
  // The true mesh is the registration's surface re-triangulated: other vertices, same surface.
  const varen::model::TriangleMesh mesh =
      varen::model::read_mesh(out_ + "/horse_a/sequences/walk/frame_000000/model.ply");
  const varen::tools::Subdivision finer = varen::tools::subdivide_midpoints(mesh.vertices, mesh.faces);
  varen::model::TriangleMesh truth;
  truth.vertices = finer.vertices;
  truth.faces = finer.faces;
  fs::create_directories(tree_.path("gt/horse_a/sequences/walk"));
  varen::model::write_mesh_ply(tree_.path("gt/horse_a/sequences/walk/frame_000000.mesh.ply"), truth);
  const auto eval = run_varen("eval " + out_ + " --model " + model_ + " --ground-truth " + tree_.path("gt") +
                              " --sample-area-mm2 400 --threads 1");
  ASSERT_EQ(eval.status, 0) << eval.output;
  EXPECT_NE(eval.output.find("to the true surface: model fit 0.00 mm"), std::string::npos) << eval.output;
  const nlohmann::json json = nlohmann::json::parse(varen::read_file(out_ + "/eval.json"));
  const nlohmann::json& frame = json["sequences"][0]["frames"][0];
  EXPECT_TRUE(frame["vertex_error_mm"].is_null());
  EXPECT_TRUE(frame["truth_errors"].is_null());
  EXPECT_EQ(frame["surface_truth"]["true_vertices"], truth.num_vertices());
  EXPECT_LT(frame["surface_truth"]["model_fit_mm"]["from_truth_subset"]["max"].get<double>(), 1e-3);
  EXPECT_GT(frame["surface_truth"]["model_fit_mm"]["from_truth_subset"]["count"].get<int>(), 0);
  EXPECT_TRUE(frame["drift"]["refined_mm"].is_null());
  EXPECT_EQ(json["run"]["surface_frames"], 1);
  EXPECT_EQ(json["run"]["vertex_error_frames"], 0);
  const std::string csv = varen::read_file(out_ + "/eval.csv");
  EXPECT_NE(csv.find(",model_to_truth_mean_mm,"), std::string::npos);
  EXPECT_NE(csv.find("," + std::to_string(truth.num_vertices()) + ",0.0000,"), std::string::npos) << csv;
  const auto report = run_varen("report " + out_ + " --model /nonexistent.npz --out " + tree_.path("r.html"));
  ASSERT_EQ(report.status, 0) << report.output;
  EXPECT_NE(varen::read_file(tree_.path("r.html")).find("true surface to model fit"), std::string::npos);
}

TEST_F(EvalReportCommands, ReportWithoutEvalJsonEvaluatesFirstAndWritesOnlyTheReport) {
  const auto report = run_varen("report " + out_ + " --model " + model_);
  ASSERT_EQ(report.status, 0) << report.output;
  EXPECT_TRUE(fs::is_regular_file(fs::path(out_) / "report.html"));
  EXPECT_FALSE(fs::exists(fs::path(out_) / "eval.json"));
}

TEST_F(EvalReportCommands, MissingOutputFolderIsOneErrorAndNoOutput) {
  for (const char* command : {"eval", "report"}) {
    const auto run = run_varen(std::string(command) + " " + tree_.path("nothing") + " --model " + model_);
    EXPECT_EQ(run.status, 1) << command;
    EXPECT_EQ(run.output.rfind("error: ", 0), 0u) << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
    EXPECT_NE(run.output.find(tree_.path("nothing")), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(tree_.path("nothing")));
  }
}

TEST_F(EvalReportCommands, UnknownPartNameIsOneErrorAndNoOutput) {
  varen::write_file_atomically(tree_.path("eval-config.json"), R"({"exclude_parts": ["Head", "Hooves"]})");
  for (const char* command : {"eval", "report"}) {
    const auto run = run_varen(std::string(command) + " " + out_ + " --model " + model_ + " --config " +
                               tree_.path("eval-config.json"));
    EXPECT_EQ(run.status, 1) << command;
    EXPECT_EQ(run.output.rfind("error: ", 0), 0u) << run.output;
    EXPECT_NE(run.output.find("unknown part 'Hooves' of model"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(fs::path(out_) / "eval.json"));
    EXPECT_FALSE(fs::exists(fs::path(out_) / "eval.csv"));
    EXPECT_FALSE(fs::exists(fs::path(out_) / "report.html"));
  }
}

}  // namespace

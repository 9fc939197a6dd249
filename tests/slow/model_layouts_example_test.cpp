// The README's main job on the shipped example dataset with the default model in other layouts
// (`--model`): the official VAREN download as `varen model convert --layout varen` writes it, in the
// default model's frame and rotated into VAREN's (x forward, z up), and an hSMAL pickle (36 joints,
// no scapulae, no muscles; tests/support/hsmal_layout.h). The VAREN-layout runs must give the
// default archive's figures within 5%, at the model's full resolution; the hSMAL run must go on
// past the configs' scapulae, reporting each skipped name once. Minutes (four registrations of 2
// prototypes and 16 frames), hence the `slow` label.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/cli_run.h"
#include "support/default_horse.h"
#include "support/hsmal_layout.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/official_model_writer.h"

namespace varen {
namespace {

namespace fs = std::filesystem;

class SlowModelLayouts : public ::testing::Test {
 protected:
  void SetUp() override {
    dataset_ = fs::path(VAREN_BINARY_DIR) / "examples" / "horses";
    if (!fs::is_directory(dataset_)) GTEST_SKIP() << "run tools/setup.sh first";
    scratch_ = fs::temp_directory_path() / ("varen-slow-layouts-" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override {
    if (!scratch_.empty()) fs::remove_all(scratch_);
  }

  // `varen register` and `varen eval --ground-truth` with `model_flags` into OUT = scratch/name;
  // the run's eval.json "run" figures. `warnings` gets register's stderr.
  nlohmann::json register_and_evaluate(const std::string& name, const std::string& model_flags,
                                       std::string* warnings = nullptr) {
    const fs::path out = scratch_ / name;
    std::string error;
    EXPECT_EQ(testing::run_varen("register " + dataset_.string() + " --out " + out.string() + " " + model_flags +
                                     " --quiet",
                                 scratch_, &error),
              0)
        << error;
    if (warnings) *warnings = error;
    const nlohmann::json summary = nlohmann::json::parse(read_file((out / "summary.json").string()));
    EXPECT_EQ(summary["counts"]["prototypes_ok"], 2) << name << summary["failures"].dump();
    EXPECT_EQ(summary["counts"]["frames_ok"], 16) << name << summary["failures"].dump();
    EXPECT_EQ(summary["counts"]["frames_exported"], 16) << name;
    for (const char* sequence : {"horse_000/sequences/walk-in-place", "horse_001/sequences/lift-front"})
      EXPECT_TRUE(fs::is_regular_file(out / sequence / "alignments.npz")) << name << " " << sequence;
    EXPECT_EQ(testing::run_varen("eval " + out.string() + " --ground-truth " + (dataset_ / "ground-truth").string() +
                                     " " + model_flags,
                                 scratch_, &error),
              0)
        << error;
    const nlohmann::json run = nlohmann::json::parse(read_file((out / "eval.json").string()))["run"];
    std::printf("%-8s model fit %.3f mm, refined %.3f mm vertex error; surface to truth %.3f / %.3f mm; refined drift "
                "median %.3f mm\n",
                name.c_str(), run["model_vertex_error_mean_mm"].get<double>(),
                run["refined_vertex_error_mean_mm"].get<double>(), run["model_surface_mm"]["to_truth"]["mean"].get<double>(),
                run["refined_surface_mm"]["to_truth"]["mean"].get<double>(),
                run["refined_drift_mm"]["median"].get<double>());
    return run;
  }

  int refined_vertices(const std::string& name) const {
    return static_cast<int>(
        model::read_mesh((scratch_ / name / "horse_000/sequences/walk-in-place/frame_000003/refined.ply").string())
            .vertices.rows());
  }

  fs::path dataset_, scratch_;
};

// The layouts have no key for the low-resolution prefix, so the user names the default horse's.
std::string default_low_res_flag() {
  return " --low-res-vertices " + std::to_string(testing::built_default_horse().low_res_vertex_count);
}

void expect_within_five_percent(const nlohmann::json& run, const nlohmann::json& reference, const std::string& name) {
  auto near = [&](double value, double expected, const char* what) {
    EXPECT_NEAR(value, expected, 0.05 * expected) << name << ": " << what;
  };
  near(run["model_vertex_error_mean_mm"], reference["model_vertex_error_mean_mm"], "model fit vertex error");
  near(run["refined_vertex_error_mean_mm"], reference["refined_vertex_error_mean_mm"], "refined vertex error");
  for (const char* mesh : {"model_surface_mm", "refined_surface_mm"})
    for (const char* way : {"to_truth", "from_truth"}) near(run[mesh][way]["mean"], reference[mesh][way]["mean"], mesh);
  near(run["refined_drift_mm"]["median"], reference["refined_drift_mm"]["median"], "refined drift");
}

TEST_F(SlowModelLayouts, VarensLayoutInEitherFrameRegistersTheExampleAsTheDefaultArchiveDoes) {
  const std::string archive = testing::built_default_horse_path();
  const nlohmann::json reference = register_and_evaluate("archive", "--model " + archive);
  std::string error;
  for (const char* axes : {"", "x-forward,z-up"}) {
    const std::string name = *axes ? "z-up" : "y-up";
    const fs::path folder = scratch_ / ("varen-" + name);
    ASSERT_EQ(testing::run_varen("model convert " + archive + " --layout varen --out " + folder.string() +
                                     (*axes ? std::string(" --out-axes ") + axes : ""),
                                 scratch_, &error),
              0)
        << error;
    const nlohmann::json run = register_and_evaluate(name, "--model " + folder.string() + default_low_res_flag());
    expect_within_five_percent(run, reference, name);
    EXPECT_EQ(refined_vertices(name), testing::built_default_horse().num_vertices()) << name;
  }
}

TEST_F(SlowModelLayouts, AnHsmalPickleRegistersTheExampleWithTheScapulaeSkippedOnce) {
  const std::string pickle = (scratch_ / "HSMAL.pkl").string();
  model::save_smpl_pickle(testing::hsmal_layout(testing::built_default_horse()), pickle);
  std::string warnings;
  const nlohmann::json run = register_and_evaluate("hsmal", "--model " + pickle + default_low_res_flag(), &warnings);
  for (const std::string config : {"prototype.json", "tracking.json", "postclean.json", "landmarks.json"}) {
    for (const std::string joint : {"LScapula", "RScapula"}) {
      size_t count = 0;
      std::istringstream lines(warnings);
      for (std::string line; std::getline(lines, line);)
        count += line.find(config) != std::string::npos && line.find("'" + joint + "'") != std::string::npos;
      EXPECT_EQ(count, config == "landmarks.json" ? (joint == "LScapula" ? 1u : 0u) : 1u)
          << config << " " << joint << "\n" << warnings;
    }
  }
  EXPECT_EQ(refined_vertices("hsmal"), testing::built_default_horse().num_vertices());
  // Without the muscle deformer and the scapulae, the fit is worse than the default model's, not lost.
  EXPECT_LE(run["model_vertex_error_mean_mm"].get<double>(), 5.0);
  EXPECT_LE(run["refined_surface_mm"]["to_truth"]["mean"].get<double>(), 1.0);
}

}  // namespace
}  // namespace varen

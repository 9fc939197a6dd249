// The README's main job on the shipped example dataset (tools/scripts/make-example-data.sh: 2 horses, one
// 8-frame sequence each, millimetre scans) with the default model and the shipped configs:
// `varen register`, `varen eval --ground-truth`, `varen report`, asserting the tracking and
// prototype targets (vertex error of the model fit over the full-resolution mesh, ears and tail
// left out by share/configs/vertex_error.json), that every frame is exported, and that the
// report is written. Prints the per-frame table of docs/BENCHMARKS.md "Refinement" (from tracked
// frames). Minutes (about 2 on an idle 2-core machine), hence the `slow` label.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/cli_run.h"
#include "varen/model/io/atomic_file.h"

namespace varen {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_file(path.string())); }

TEST(SlowBatchRegister, TheExampleDatasetMeetsTheTrackingTargetsAndIsExportedAndReported) {
  const fs::path dataset = fs::path(VAREN_BINARY_DIR) / "examples" / "horses";
  const fs::path model = fs::path(VAREN_BINARY_DIR) / "share" / "models" / "horse-default" / "model.npz";
  if (!fs::is_directory(dataset) || !fs::is_regular_file(model)) GTEST_SKIP() << "run tools/setup.sh first";
  const fs::path scratch = fs::temp_directory_path() / ("varen-slow-batch-" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  const fs::path out = scratch / "out";
  const std::string model_flag = " --model " + model.string();
  std::string error;
  // The README's command (one job, every core), so the numbers are the README's.
  ASSERT_EQ(testing::run_varen("register " + dataset.string() + " --out " + out.string() + model_flag + " --quiet",
                               scratch, &error),
            0)
      << error;
  const nlohmann::json summary = read_json(out / "summary.json");
  EXPECT_EQ(summary["counts"]["frames"], 16);
  EXPECT_EQ(summary["counts"]["frames_ok"], 16) << summary["failures"].dump();
  EXPECT_EQ(summary["counts"]["prototypes_ok"], 2);
  // The example scans show the whole horse: no frame is flagged missing_part, all are exported.
  EXPECT_EQ(summary["counts"]["frames_exported"], 16);
  const nlohmann::json& frame_phases = summary["timings"]["frame_phases"];
  EXPECT_EQ(frame_phases["items"], 16);
  for (const char* phase : {"clean", "fit", "refine", "postclean"})
    EXPECT_GT(frame_phases["seconds"][phase].get<double>(), 0.0) << phase;

  // The registration targets, measured by `varen eval` over the vertex subset of share/configs/vertex_error.json.
  const nlohmann::json vertex_error_config =
      read_json(fs::path(VAREN_SOURCE_DIR) / "share" / "configs" / "vertex_error.json");
  const fs::path registration_subset = scratch / "registration-subset.json";
  write_file_atomically(registration_subset.string(),
                        nlohmann::json{{"exclude_parts", vertex_error_config["excluded_parts"]}}.dump());
  const std::string truth = " --ground-truth " + (dataset / "ground-truth").string();
  ASSERT_EQ(
      testing::run_varen("eval " + out.string() + truth + " --config " + registration_subset.string() + model_flag,
                         scratch, &error),
      0)
      << error;
  const nlohmann::json registration_eval = read_json(out / "eval.json");
  ASSERT_EQ(registration_eval["sequences"].size(), 2u);
  for (const nlohmann::json& sequence : registration_eval["sequences"]) {
    EXPECT_EQ(sequence["summary"]["vertex_error_frames"], 8);
    EXPECT_LE(sequence["summary"]["model_vertex_error_mean_mm"].get<double>(), 6.0) << sequence["horse"];
    for (const nlohmann::json& frame : sequence["frames"])
      EXPECT_LE(frame["truth_errors"]["model_fit_mm"]["mean"].get<double>(), 15.0)
          << sequence["horse"] << "/" << frame["frame"];
  }
  ASSERT_EQ(registration_eval["prototypes"]["frames"].size(), 2u);
  for (const nlohmann::json& prototype : registration_eval["prototypes"]["frames"])
    EXPECT_LE(prototype["truth_errors"]["model_fit_mm"]["mean"].get<double>(), 8.0) << prototype["horse"];

  // The evaluation the README runs (the paper's subset), its table, and the report.
  ASSERT_EQ(testing::run_varen("eval " + out.string() + truth + model_flag, scratch, &error), 0) << error;
  const nlohmann::json evaluation = read_json(out / "eval.json");
  std::printf("%-10s %-14s %-13s %9s %9s %8s %9s %9s\n", "horse", "sequence", "frame", "model", "refined", "with data",
              "model", "refined");
  for (const nlohmann::json& sequence : evaluation["sequences"]) {
    for (const nlohmann::json& frame : sequence["frames"]) {
      const nlohmann::json& t = frame["truth_errors"];
      std::printf("%-10s %-14s %-13s %9.2f %9.2f %8d %9.2f %9.2f\n", sequence["horse"].get<std::string>().c_str(),
                  sequence["sequence"].get<std::string>().c_str(), frame["frame"].get<std::string>().c_str(),
                  t["model_fit_mm"]["mean"].get<double>(), t["refined_mm"]["mean"].get<double>(),
                  t["with_data"]["vertices"].get<int>(), t["with_data"]["model_fit_mm"]["mean"].get<double>(),
                  t["with_data"]["refined_mm"]["mean"].get<double>());
    }
  }
  const nlohmann::json& run = evaluation["run"];
  std::printf(
      "run: model fit %.2f mm, refined %.2f mm; where the scan has data (%g mm): model fit %.2f mm, refined %.2f mm\n",
      run["model_vertex_error_mean_mm"].get<double>(), run["refined_vertex_error_mean_mm"].get<double>(),
      evaluation["coverage_radius_mm"].get<double>(), run["model_with_data_mean_mm"].get<double>(),
      run["refined_with_data_mean_mm"].get<double>());
  EXPECT_EQ(run["refined_frames"], 16);
  // The refinement moves the surface onto the scan, never away from the truth where there is data.
  EXPECT_LE(run["refined_with_data_mean_mm"].get<double>(), run["model_with_data_mean_mm"].get<double>());

  ASSERT_EQ(testing::run_varen("report " + out.string() + model_flag, scratch, &error), 0) << error;
  const std::string html = read_file((out / "report.html").string());
  for (const nlohmann::json& sequence : evaluation["sequences"])
    EXPECT_NE(html.find(sequence["sequence"].get<std::string>()), std::string::npos);
  // A worst and a median frame picture per sequence.
  size_t pictures = 0;
  for (size_t at = html.find("data:image/png;base64,"); at != std::string::npos;
       at = html.find("data:image/png;base64,", at + 1))
    ++pictures;
  EXPECT_EQ(pictures, 4u);
  fs::remove_all(scratch);
}

}  // namespace
}  // namespace varen

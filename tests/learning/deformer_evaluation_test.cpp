// The comparison tables' statistics against hand-computed values, and the tables of a run whose
// scans and ground truth are the surfaces of a known deformer.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "random_deformer.h"
#include "support/batch_out_tree.h"
#include "support/test_models.h"
#include "varen/learning/deformer_evaluation.h"
#include "varen/learning/muscle_learning.h"
#include "varen/learning/paired_statistics.h"
#include "varen/model/error.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/params_io.h"
#include "varen/tools/batch/run_outputs.h"

namespace varen::learning {
namespace {

// A random model without correctives (what the run registered with) and the same model with a
// random deformer of its muscles (what the data was made with).
struct FittedAndTrueModels {
  model::BodyModel fitted, truth;
};

FittedAndTrueModels fitted_and_true_models() {
  FittedAndTrueModels models;
  models.fitted = testing::make_random_model(testing::RandomModelSpec::small());
  models.fitted.muscles.reset();
  models.truth = models.fitted;
  models.truth.muscles = random_selected_deformer(models.fitted, 2, 0.02);
  return models;
}

// The tables' two rows: the fitted model without correctives, the true one with its deformer.
std::vector<DeformerRow> baseline_and_true_rows(const model::BodyModel& fitted, const model::BodyModel& truth) {
  return {{"baseline", "fitted", fitted, model::PoseCorrectives::None},
          {"muscles", "truth", truth, model::PoseCorrectives::Auto}};
}

// Every 2nd frame and horse_1 held out, the two rows compared, `truth` the reference.
DeformerEvaluationOptions baseline_against_truth(const model::BodyModel& truth) {
  DeformerEvaluationOptions options;
  options.holdout.every_kth_frame = 2;
  options.holdout.horses = {"horse_1"};
  options.compared_a = "baseline";
  options.reference = truth;
  return options;
}

// A run of two horses x four frames of a walk whose scans and refined registrations are `truth`'s
// surfaces at random poses (one random shape per horse), registered with `fitted`; with `ground_truth`, the true
// surfaces in its tree too: horse_0's as meshes, horse_1's as params (to be posed by `truth`).
void write_deformed_run(const testing::BatchOutTree& tree, const model::BodyModel& fitted,
                        const model::BodyModel& truth, const testing::BatchOutTree* ground_truth = nullptr) {
  for (int h = 0; h < 2; ++h) {
    const std::string horse = "horse_" + std::to_string(h);
    std::filesystem::path truth_dir;
    if (ground_truth) {
      truth_dir = ground_truth->root() / horse / "sequences" / "walk";
      std::filesystem::create_directories(truth_dir);
    }
    for (int t = 0; t < 4; ++t) {
      const std::string frame = "frame_00000" + std::to_string(t);
      model::Params params = testing::make_random_params(fitted, 50 * h + t, 0.5);
      params.betas = testing::make_random_params(fitted, 50 * h, 0.5).betas;  // tracking keeps a horse's shape
      model::TriangleMesh mesh;
      mesh.vertices = model::evaluate(truth, params).vertices;
      mesh.faces = fitted.faces;
      const std::string dir = tree.write_frame(horse, "walk", frame, mesh, mesh.vertices, "ok", "", {}, "refined.ply");
      model::write_params(dir + "/params.json", params, fitted);
      if (!ground_truth) continue;
      if (h == 0)
        model::write_mesh_ply((truth_dir / (frame + ".mesh.ply")).string(), mesh);
      else
        model::write_params((truth_dir / (frame + ".params.json")).string(), params, truth);
    }
  }
}

TEST(PairedStatistics, MeanAndSampleStandardDeviation) {
  const SampleSummary summary = summarize_sample({2.0, 4.0, 4.0, 5.0});
  EXPECT_EQ(summary.count, 4);
  EXPECT_DOUBLE_EQ(summary.mean, 3.75);
  EXPECT_NEAR(summary.std, std::sqrt(4.75 / 3.0), 1e-15);  // Squares 3.0625 + 0.0625 * 2 + 1.5625.
  EXPECT_EQ(summarize_sample({1.5}).std, 0.0);
}

TEST(PairedStatistics, WilcoxonWithAZeroAndATie) {
  // Differences 1, -2, 3, 3, 0, 4: the zero is dropped; |d| ranks 1, 2, 3.5, 3.5, 5; W+ = 13;
  // sigma^2 = 5 * 6 * 11 / 24 - (2^3 - 2) / 48 = 13.625; z = (13 - 7.5) / sqrt(13.625).
  const WilcoxonTest test = wilcoxon_signed_rank({2, 0, 5, 4, 7, 9}, {1, 2, 2, 1, 7, 5});
  EXPECT_EQ(test.pairs, 5);
  EXPECT_DOUBLE_EQ(test.w_plus, 13.0);
  EXPECT_NEAR(test.z, 1.490028015252912, 1e-12);
  EXPECT_NEAR(test.p_value, 0.13621686984456766, 1e-12);
}

TEST(PairedStatistics, WilcoxonOfIdenticalListsHasNoEvidence) {
  const WilcoxonTest test = wilcoxon_signed_rank({1, 2, 3}, {1, 2, 3});
  EXPECT_EQ(test.pairs, 0);
  EXPECT_EQ(test.p_value, 1.0);
  EXPECT_THROW(wilcoxon_signed_rank({1, 2}, {1}), Error);
}

TEST(DeformerEvaluation, TheDeformerTheScansWereMadeWithFitsThemAndTheBaselineDoesNot) {
  const auto [fitted, truth] = fitted_and_true_models();
  testing::BatchOutTree tree;
  write_deformed_run(tree, fitted, truth);
  const std::vector<DeformerRow> rows = baseline_and_true_rows(fitted, truth);
  DeformerEvaluationOptions options = baseline_against_truth(truth);
  const DeformerEvaluationResult result =
      evaluate_deformers(tools::read_batch_outputs(tree.root().string()), fitted, rows, {}, options);
  EXPECT_EQ(result.in_shape.frames, 2);
  EXPECT_EQ(result.out_shape.frames, 4);
  for (const DeformerTable* table : {&result.in_shape, &result.out_shape}) {
    ASSERT_EQ(table->rows.size(), 2u);
    EXPECT_GT(table->rows[0].mesh_to_scan_mm.mean, 1.0);
    EXPECT_LT(table->rows[1].mesh_to_scan_mm.mean, 1e-3);  // float32 scan coordinates.
    // Against the deformer the data was made with: the baseline misses all of its offsets, the row
    // that is that deformer none.
    EXPECT_GT(table->reference_offsets_rms_mm.mean, 1.0);
    EXPECT_NEAR(table->rows[0].offset_error_rms_mm.mean, table->reference_offsets_rms_mm.mean, 1e-9);
    EXPECT_LT(table->rows[1].offset_error_rms_mm.mean, 1e-9);
    // Along the normals: a part of the whole, the baseline's again the reference's own.
    EXPECT_GT(table->reference_normal_offsets_rms_mm.mean, 0.2 * table->reference_offsets_rms_mm.mean);
    EXPECT_LT(table->reference_normal_offsets_rms_mm.mean, table->reference_offsets_rms_mm.mean);
    EXPECT_NEAR(table->rows[0].normal_offset_error_rms_mm.mean, table->reference_normal_offsets_rms_mm.mean, 1e-9);
    EXPECT_LT(table->rows[1].normal_offset_error_rms_mm.mean, 1e-9);
    // Centred on each horse's mean: what the pose changes, a part of the whole, the baseline's again
    // the reference's own.
    ASSERT_TRUE(table->reference_within_horse_offsets_rms_mm.has_value());
    EXPECT_GT(*table->reference_within_horse_offsets_rms_mm, 1.0);
    EXPECT_LT(*table->reference_within_horse_offsets_rms_mm, table->reference_offsets_rms_mm.mean);
    EXPECT_NEAR(*table->rows[0].within_horse_offset_error_rms_mm, *table->reference_within_horse_offsets_rms_mm, 1e-9);
    EXPECT_LT(*table->rows[1].within_horse_offset_error_rms_mm, 1e-9);
    ASSERT_TRUE(table->mesh_to_scan_test.has_value());
    EXPECT_EQ(table->mesh_to_scan_test->pairs, table->frames);
  }
  const std::string markdown = deformer_evaluation_markdown(result);
  EXPECT_NE(markdown.find("| muscles | "), std::string::npos) << markdown;

  model::BodyModel other = fitted;
  other.v_template.conservativeResize(fitted.num_vertices() - 1, 3);
  EXPECT_THROW(evaluate_deformers(tools::read_batch_outputs(tree.root().string()), fitted,
                                  {{"other", "other.npz", other, model::PoseCorrectives::None}}, {}, options),
               Error);
}

TEST(DeformerEvaluation, AnOffsetOfTheBetasAloneIsNotPartOfWhatChangesWithinAHorse) {
  const auto [fitted, truth] = fitted_and_true_models();
  testing::BatchOutTree tree;
  write_deformed_run(tree, fitted, truth);
  // The true deformer plus offsets driven by the betas alone (selected in every muscle): the same
  // at every pose of one horse, another for the other horse.
  model::BodyModel shifted = truth;
  model::MuscleDeformer& deformer = *shifted.muscles;
  ASSERT_TRUE((deformer.A.rightCols<2>().array() == 1.0).all() && (deformer.W_m.rightCols<2>().array() == 1.0).all());
  for (Eigen::MatrixXd& decoder : deformer.decoders) {
    decoder.col(decoder.cols() - 2).array() += 0.02;
    decoder.col(decoder.cols() - 1).array() -= 0.03;
  }
  const std::vector<DeformerRow> rows = {{"baseline", "fitted", fitted, model::PoseCorrectives::None},
                                         {"shifted", "shifted", shifted, model::PoseCorrectives::Auto}};
  const DeformerEvaluationResult result = evaluate_deformers(tools::read_batch_outputs(tree.root().string()), fitted,
                                                             rows, {}, baseline_against_truth(truth));
  for (const DeformerTable* table : {&result.in_shape, &result.out_shape}) {
    EXPECT_GT(table->rows[1].offset_error_rms_mm.mean, 0.5) << table->name;
    // Zero but for the rounding of a difference of sums of squares.
    EXPECT_LT(*table->rows[1].within_horse_offset_error_rms_mm, 1e-4) << table->name;
  }
  EXPECT_NE(deformer_evaluation_markdown(result).find("| within each horse (mm) |"), std::string::npos);
  const nlohmann::json json = deformer_evaluation_json(result);
  EXPECT_TRUE(json["in_shape"]["rows"][1]["within_horse_offset_error_rms_mm"].is_number());
  EXPECT_TRUE(json["out_shape"]["reference_within_horse_offsets_rms_mm"].is_number());

  // Without a reference there is nothing to centre.
  DeformerEvaluationOptions no_reference = baseline_against_truth(truth);
  no_reference.reference.reset();
  const DeformerEvaluationResult plain =
      evaluate_deformers(tools::read_batch_outputs(tree.root().string()), fitted, rows, {}, no_reference);
  EXPECT_FALSE(plain.in_shape.rows[1].within_horse_offset_error_rms_mm.has_value());
  EXPECT_TRUE(deformer_evaluation_json(plain)["in_shape"]["reference_within_horse_offsets_rms_mm"].is_null());
}

TEST(DeformerEvaluation, TheTrueSurfaceOfTheDeformerTheDataWasMadeWithIsMetByItsRowOnly) {
  const auto [fitted, truth] = fitted_and_true_models();
  testing::BatchOutTree tree, ground_truth;
  write_deformed_run(tree, fitted, truth, &ground_truth);
  const std::vector<DeformerRow> rows = baseline_and_true_rows(fitted, truth);
  DeformerEvaluationOptions options = baseline_against_truth(truth);
  options.ground_truth_dir = ground_truth.root().string();
  options.surface.sample_area = 2e-3;  // Coarse samples: the answers are 0 and millimetres.
  const tools::BatchOutputs outputs = tools::read_batch_outputs(tree.root().string());
  const DeformerEvaluationResult result = evaluate_deformers(outputs, fitted, rows, {}, options);
  for (const DeformerTable* table : {&result.in_shape, &result.out_shape}) {
    ASSERT_EQ(table->rows.size(), 2u);
    EXPECT_EQ(table->rows[0].to_truth_mm.count, table->frames);
    EXPECT_GT(table->rows[0].to_truth_mm.mean, 0.5);
    EXPECT_GT(table->rows[0].from_truth_mm.mean, 0.5);
    EXPECT_LT(table->rows[1].to_truth_mm.mean, 1e-3);  // float32 true-mesh coordinates (horse_0).
    EXPECT_LT(table->rows[1].from_truth_mm.mean, 1e-3);
  }
  for (const FrameDeformerErrors& frame : result.frames)
    EXPECT_NE(frame.ground_truth.find(frame.horse == "horse_0" ? ".mesh.ply" : ".params.json"), std::string::npos);
  EXPECT_NE(deformer_evaluation_markdown(result).find("to true surface"), std::string::npos);
  EXPECT_TRUE(deformer_evaluation_json(result)["in_shape"]["rows"][1]["to_truth_mm"].is_object());

  // A held-out frame without ground truth is named; a frame trained on needs none.
  std::filesystem::remove(ground_truth.root() / "horse_0" / "sequences" / "walk" / "frame_000000.mesh.ply");
  EXPECT_NO_THROW(evaluate_deformers(outputs, fitted, rows, {}, options));
  std::filesystem::remove(ground_truth.root() / "horse_0" / "sequences" / "walk" / "frame_000001.mesh.ply");
  try {
    evaluate_deformers(outputs, fitted, rows, {}, options);
    ADD_FAILURE() << "expected an error for the missing ground truth";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("frame_000001.mesh.ply"), std::string::npos) << error.what();
  }
}

TEST(LearnEvaluateCommand, GroundTruthAddsTheTrueSurfaceDistancesAndAMissingFolderIsOneErrorLine) {
  const auto [fitted, truth] = fitted_and_true_models();
  testing::BatchOutTree tree, ground_truth;
  write_deformed_run(tree, fitted, truth, &ground_truth);
  model::save_model_npz(fitted, tree.path("fitted.npz"));
  model::save_model_npz(truth, tree.path("truth.npz"));
  const std::string command = "learn evaluate " + tree.root().string() + " --model " + tree.path("fitted.npz") +
                              " --row muscles=" + tree.path("truth.npz") +
                              " --holdout-every 2 --holdout-horse horse_1 --compare baseline,muscles"
                              " --reference-model " +
                              tree.path("truth.npz") + " --ground-truth ";
  const testing::CommandRun run = testing::run_varen(command + ground_truth.root().string());
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("to true surface"), std::string::npos) << run.output;
  std::ifstream file(tree.path("learn-evaluation.json"));
  const nlohmann::json report = nlohmann::json::parse(file);
  for (const char* table : {"in_shape", "out_shape"}) {
    const nlohmann::json& rows = report[table]["rows"];
    EXPECT_GT(rows[0]["to_truth_mm"]["mean"].get<double>(), 0.5) << table;
    EXPECT_LT(rows[1]["to_truth_mm"]["mean"].get<double>(), 1e-3) << table;
    EXPECT_LT(rows[1]["from_truth_mm"]["mean"].get<double>(), 1e-3) << table;
  }

  // A figure per test set, each of its set's frame farthest from the rest pose, listed in the file.
  ASSERT_EQ(report["figures"].size(), 2u);
  for (const nlohmann::json& figure : report["figures"]) {
    const std::string set = figure["set"];
    EXPECT_EQ(figure["file"], "learn-evaluation-" + set + ".png");
    EXPECT_TRUE(std::filesystem::is_regular_file(tree.path(figure["file"]))) << set;
    EXPECT_EQ(figure["rows"], nlohmann::json({"baseline", "muscles"}));
    EXPECT_EQ(figure["coloured_row"], "muscles");
    EXPECT_EQ(figure["horse"], set == "in_shape" ? "horse_0" : "horse_1");
  }

  // The report reads the tables and the figures learn evaluate wrote.
  const testing::CommandRun reported = testing::run_varen(
      "report " + tree.root().string() + " --model " + tree.path("fitted.npz") + " --out " + tree.path("report.html"));
  ASSERT_EQ(reported.status, 0) << reported.output;
  std::ifstream html_file(tree.path("report.html"));
  const std::string html((std::istreambuf_iterator<char>(html_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<h2>Learned deformers</h2>"), std::string::npos);
  EXPECT_NE(html.find("<th>to true surface mean</th>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"text\">muscles</td>"), std::string::npos);
  EXPECT_NE(html.find("<img alt=\"out_shape\" src=\"data:image/png;base64,"), std::string::npos);
  EXPECT_NE(html.find("muscles coloured by body part"), std::string::npos);
  std::filesystem::remove(tree.path("learn-evaluation-in_shape.png"));
  const testing::CommandRun unreadable = testing::run_varen(
      "report " + tree.root().string() + " --model " + tree.path("fitted.npz") + " --out " + tree.path("report2.html"));
  EXPECT_EQ(unreadable.status, 1);
  EXPECT_NE(unreadable.output.find(tree.path("learn-evaluation-in_shape.png")), std::string::npos) << unreadable.output;

  const testing::CommandRun unknown_frame =
      testing::run_varen(command + ground_truth.root().string() + " --figure-frame horse_0/walk/frame_000000 --out " +
                         tree.path("bad-frame"));
  EXPECT_EQ(unknown_frame.status, 1);
  EXPECT_NE(unknown_frame.output.find("figure frame 'horse_0/walk/frame_000000' is not one of the held-out frames"),
            std::string::npos)
      << unknown_frame.output;
  EXPECT_FALSE(std::filesystem::exists(tree.path("bad-frame.md")));
  EXPECT_FALSE(std::filesystem::exists(tree.path("bad-frame-in_shape.png")));

  const std::string missing = tree.path("no-such-ground-truth");
  const testing::CommandRun bad = testing::run_varen(command + missing + " --out " + tree.path("bad"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.output, "error: " + missing + ": no such ground-truth folder\n");
  EXPECT_FALSE(std::filesystem::exists(tree.path("bad.md")));
}

}  // namespace
}  // namespace varen::learning

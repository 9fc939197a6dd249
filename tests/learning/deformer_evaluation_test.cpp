// The comparison tables' statistics against hand-computed values, and the tables of a run whose
// scans are the surfaces of a known deformer.

#include <gtest/gtest.h>

#include <cmath>

#include "support/batch_out_tree.h"
#include "random_deformer.h"
#include "support/test_models.h"
#include "varen/learning/deformer_evaluation.h"
#include "varen/learning/muscle_learning.h"
#include "varen/learning/paired_statistics.h"
#include "varen/model/error.h"
#include "varen/model/io/params_io.h"
#include "varen/tools/batch/run_outputs.h"

namespace varen::learning {
namespace {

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
  model::BodyModel fitted = testing::make_random_model(testing::RandomModelSpec::small());
  fitted.muscles.reset();
  model::BodyModel truth = fitted;
  truth.muscles = random_selected_deformer(fitted, 2, 0.02);
  testing::BatchOutTree tree;
  for (int h = 0; h < 2; ++h) {
    for (int t = 0; t < 4; ++t) {
      model::Params params = testing::make_random_params(fitted, 50 * h + t, 0.5);
      model::TriangleMesh mesh;
      mesh.vertices = model::evaluate(truth, params).vertices;
      mesh.faces = fitted.faces;
      const std::string dir = tree.write_frame("horse_" + std::to_string(h), "walk", "frame_00000" + std::to_string(t),
                                               mesh, mesh.vertices, "ok", "", {}, "refined.ply");
      model::write_params(dir + "/params.json", params, fitted);
    }
  }
  const std::vector<DeformerRow> rows = {{"baseline", "fitted", fitted, model::PoseCorrectives::None},
                                         {"muscles", "truth", truth, model::PoseCorrectives::Auto}};
  DeformerEvaluationOptions options;
  options.holdout.every_kth_frame = 2;
  options.holdout.horses = {"horse_1"};
  options.compared_a = "baseline";
  options.reference = truth;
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

}  // namespace
}  // namespace varen::learning

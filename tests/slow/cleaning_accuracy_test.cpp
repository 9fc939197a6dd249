// The cleaning and post-cleaning targets measured on the default horse:
// 24 simulated frames (six motions, four frames each, each sequence with its own heading, floor
// tilt and handler placement) of about 200k raw points. Prints the table of docs/BENCHMARKS.md
// ("Cleaning accuracy on simulated frames"). Needs the default model (tools/setup.sh, or
// VAREN_MODEL). Run: build/tests/varen_slow_tests --gtest_filter=SlowCleaningAccuracy.* (prints the
// table; about 2 minutes on the shared 2-core VM), or tools/test.sh -L slow -R SlowCleaningAccuracy -V.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "support/cleaning_accuracy.h"
#include "varen/model/io/model_files.h"
#include "varen/tools/geometry/scene_mesh.h"

namespace varen::cleaning {
namespace {

using testing::CleaningTally;
using testing::KeptCount;

void print_row(const char* step, const char* what, const KeptCount& count, bool removed) {
  std::printf("| %s | %s | %lld | %.3f%% |\n", step, what, count.total,
              100.0 * (removed ? count.removed_fraction() : count.kept_fraction()));
}

TEST(SlowCleaningAccuracy, DefaultHorseOnTwentyFourFrames) {
  const model::BodyModel model = model::load_model(model::default_model_path());
  testing::SimulatedFrameSpec spec;  // 6 motions x 4 frames, 200k points.
  spec.seed = 2026;
  const std::vector<testing::SimulatedFrame> frames =
      testing::simulate_frames(model, tools::read_motions(tools::default_motions_path()), spec);
  PostcleanOptions postclean = read_postclean_config(default_postclean_config_path());
  postclean.threads = 2;
  CleaningTally cleaned, boxed, boxed_unclean;
  double worst_distance = 0.0, worst_unclean_distance = 0.0, slowest = 0.0;
  std::printf(
      "| frame | raw points | clean s | handler kept | rope kept | horse kept %% | postclean max distance (m) |\n");
  for (const testing::SimulatedFrame& frame : frames) {
    CleanOptions options;
    options.threads = 2;
    const CleanResult result = clean_scan(frame.raw, options);
    slowest = std::max(slowest, result.seconds);
    const std::vector<unsigned char> kept = testing::kept_by_cleaning(result);
    const CleaningTally tally = testing::tally_kept(frame, testing::horse_point_parts(frame, model), kept);
    cleaned.add(tally);
    PostcleanResult boxes;
    boxed.add(testing::postclean_tally(frame, model, kept, postclean, &boxes));
    worst_distance = std::max(worst_distance, boxes.max_distance);
    // What the boxes do when the cleaning left the handler whole: every point but the floor.
    std::vector<unsigned char> unclean(kept.size());
    for (std::size_t i = 0; i < unclean.size(); ++i)
      unclean[i] =
          frame.capture.labels[static_cast<Eigen::Index>(i)] != static_cast<std::uint8_t>(tools::PointLabel::Floor);
    PostcleanResult unclean_boxes;
    boxed_unclean.add(testing::postclean_tally(frame, model, unclean, postclean, &unclean_boxes));
    worst_unclean_distance = std::max(worst_unclean_distance, unclean_boxes.max_distance);
    std::printf("| %s | %lld | %.3f | %lld / %lld | %lld / %lld | %.3f | %.4f |\n", frame.name.c_str(),
                static_cast<long long>(frame.raw.size()), result.seconds, tally.handler.kept, tally.handler.total,
                tally.rope.kept, tally.rope.total, 100.0 * tally.horse.kept_fraction(), boxes.max_distance);
  }
  std::printf("\n| step | points | total | removed or kept |\n|---|---|---|---|\n");
  print_row("clean", "floor removed", cleaned.floor, true);
  print_row("clean", "handler removed", cleaned.handler, true);
  print_row("clean", "rope removed", cleaned.rope, true);
  print_row("clean", "outliers removed", cleaned.outlier, true);
  print_row("clean", "horse kept", cleaned.horse, false);
  print_row("clean", "ears kept", cleaned.ears, false);
  print_row("clean", "tail kept", cleaned.tail, false);
  print_row("clean", "hooves kept", cleaned.hooves, false);
  print_row("postclean after clean", "handler left by clean removed", boxed.handler, true);
  print_row("postclean after clean", "rope left by clean removed", boxed.rope, true);
  print_row("postclean after clean", "horse kept", boxed.horse, false);
  print_row("postclean, floor-free raw", "handler removed", boxed_unclean.handler, true);
  print_row("postclean, floor-free raw", "rope removed", boxed_unclean.rope, true);
  print_row("postclean, floor-free raw", "horse kept", boxed_unclean.horse, false);
  std::printf("| postclean after clean | handler and rope left by clean removed | %lld | %.3f%% |\n",
              boxed.handler.total + boxed.rope.total, 100.0 * testing::handler_and_rope_removed(boxed));
  std::printf("| postclean, floor-free raw | handler and rope removed | %lld | %.3f%% |\n",
              boxed_unclean.handler.total + boxed_unclean.rope.total,
              100.0 * testing::handler_and_rope_removed(boxed_unclean));
  std::printf("\nslowest clean_scan: %.3f s; largest postclean max distance: %.4f m after clean, %.4f m on raw\n",
              slowest, worst_distance, worst_unclean_distance);

  testing::expect_cleaning_targets(cleaned);
  EXPECT_GE(boxed.horse.kept_fraction(), 0.995);
  EXPECT_GE(testing::handler_and_rope_removed(boxed_unclean), 0.99);
  EXPECT_GE(boxed_unclean.horse.kept_fraction(), 0.995);
  EXPECT_LT(worst_distance, postclean.max_distance_threshold);
}

}  // namespace
}  // namespace varen::cleaning

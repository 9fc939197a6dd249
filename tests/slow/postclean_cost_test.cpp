// What the post-cleaning's per-point distance cut buys and what it costs, side by side in one run:
// the shipped default (boxes only, no cut) and a 1 cm cut (PostcleanOptions::max_point_distance
// = 0.01), on default-horse frames at the example data's 60k points and at 200k, with
//  - the ground-truth mesh as the registration (a perfect fit): what each removes of the
//    handler and rope the cleaning left, and of the hard set (every non-floor raw point, the
//    cleaning's handler step skipped), and what it keeps of the horse;
//  - a registration whose head is wrong (the true mesh with the head, mouth and ears moved
//    2.5 cm sideways): what each keeps of the horse and of its head, the part the fit missed.
// Prints the table of docs/BENCHMARKS.md ("Postclean distance cut"). Needs the default model.
// Run: build/tests/varen_slow_tests --gtest_filter=SlowPostcleanCost.* (about a minute).

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "support/cleaning_accuracy.h"
#include "varen/model/io/model_files.h"

namespace varen::cleaning {
namespace {

using testing::CleaningTally;
using testing::KeptCount;

struct Tallies {
  CleaningTally after_clean, floor_free, wrong_head;
  KeptCount head_kept;  // Head, mouth and ears of the wrong-head registration's scan.
};

// The true mesh with the head's vertices moved by `offset` (metres).
model::TriangleMesh wrong_head(const model::TriangleMesh& truth, const model::BodyModel& model,
                               const Eigen::Vector3d& offset) {
  model::TriangleMesh mesh = truth;
  for (const char* part : {"Head", "Mouth", "LEar", "REar"})
    for (int v : model.parts.at(part)) mesh.vertices.row(v) += offset.transpose();
  return mesh;
}

void print(const char* what, const KeptCount& a, const KeptCount& b, bool removed) {
  const auto pct = [&](const KeptCount& c) { return 100.0 * (removed ? c.removed_fraction() : c.kept_fraction()); };
  std::printf("| %s | %lld | %.3f%% | %.3f%% |\n", what, a.total, pct(a), pct(b));
}

TEST(SlowPostcleanCost, BoxesOnlyAgainstAOneCentimetreCut) {
  const model::BodyModel model = model::load_model(model::default_model_path());
  PostcleanOptions boxes = read_postclean_config(default_postclean_config_path());
  boxes.threads = 2;
  ASSERT_FALSE(std::isfinite(boxes.max_point_distance));
  PostcleanOptions cut = boxes;
  cut.max_point_distance = 0.01;
  for (const long long points : {60000LL, 200000LL}) {
    testing::SimulatedFrameSpec spec;
    spec.frames_per_sequence = 1;
    spec.phase_offset = 0.5;
    spec.points_per_frame = points;
    const std::vector<testing::SimulatedFrame> frames =
        testing::simulate_frames(model, tools::read_motions(tools::default_motions_path()), spec);
    Tallies tallies[2];
    for (const testing::SimulatedFrame& frame : frames) {
      CleanOptions clean_options;
      clean_options.threads = 2;
      clean_options.resample.points = 1000;  // The tallies count the points before the resampling.
      const std::vector<unsigned char> kept = testing::kept_by_cleaning(clean_scan(frame.raw, clean_options));
      std::vector<unsigned char> floor_free(kept.size());
      for (std::size_t i = 0; i < kept.size(); ++i)
        floor_free[i] =
            frame.capture.labels[static_cast<Eigen::Index>(i)] != static_cast<std::uint8_t>(tools::PointLabel::Floor);
      const model::TriangleMesh head_off = wrong_head(frame.horse, model, Eigen::Vector3d(0.0, 0.0, 0.025));
      const std::vector<std::string> parts = testing::horse_point_parts(frame, model);
      for (int s = 0; s < 2; ++s) {
        const PostcleanOptions& options = s == 0 ? boxes : cut;
        tallies[s].after_clean.add(testing::postclean_tally(frame, model, kept, options));
        tallies[s].floor_free.add(testing::postclean_tally(frame, model, floor_free, options));
        PostcleanResult result;
        tallies[s].wrong_head.add(testing::postclean_tally(frame, model, kept, options, &result, &head_off));
        std::vector<int> raw_index;
        testing::raw_subset(frame, kept, raw_index);
        std::vector<unsigned char> post(kept.size(), 0);
        for (int k : result.kept) post[static_cast<std::size_t>(raw_index[static_cast<std::size_t>(k)])] = 1;
        for (std::size_t i = 0; i < kept.size(); ++i)
          if (kept[i] && (parts[i] == "Head" || parts[i] == "Mouth" || parts[i] == "LEar" || parts[i] == "REar"))
            tallies[s].head_kept.add(post[i] != 0);
      }
    }
    std::printf("\n%lld points a frame, %zu frames | points | boxes only (default) | 1 cm cut |\n|---|---|---|---|\n",
                points, frames.size());
    print("after clean: handler + rope left removed",
          KeptCount{tallies[0].after_clean.handler.total + tallies[0].after_clean.rope.total,
                    tallies[0].after_clean.handler.kept + tallies[0].after_clean.rope.kept},
          KeptCount{tallies[1].after_clean.handler.total + tallies[1].after_clean.rope.total,
                    tallies[1].after_clean.handler.kept + tallies[1].after_clean.rope.kept},
          true);
    print("after clean: outliers left removed", tallies[0].after_clean.outlier, tallies[1].after_clean.outlier, true);
    print("after clean: horse kept", tallies[0].after_clean.horse, tallies[1].after_clean.horse, false);
    print("floor-free raw: handler removed", tallies[0].floor_free.handler, tallies[1].floor_free.handler, true);
    print("floor-free raw: rope removed", tallies[0].floor_free.rope, tallies[1].floor_free.rope, true);
    print("floor-free raw: horse kept", tallies[0].floor_free.horse, tallies[1].floor_free.horse, false);
    print("head 2.5 cm off: horse kept", tallies[0].wrong_head.horse, tallies[1].wrong_head.horse, false);
    print("head 2.5 cm off: head kept", tallies[0].head_kept, tallies[1].head_kept, false);
    // The default keeps the horse, and the part the registration missed.
    EXPECT_GE(tallies[0].after_clean.horse.kept_fraction(), 0.995);
    EXPECT_GE(tallies[0].head_kept.kept_fraction(), 0.99);
    EXPECT_GE(testing::handler_and_rope_removed(tallies[0].floor_free), 0.99);
  }
}

}  // namespace
}  // namespace varen::cleaning

// The cleaning and the post-cleaning on frames of the capture simulator, against their targets: a
// capsule horse with the VAREN joint tree, posed by the shipped motions, with floor, handler and
// lead rope, about 200k raw points a frame. The full measurement (default horse, 24 frames) is
// tests/slow/cleaning_accuracy_test.cpp; these few frames assert the same targets in seconds.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdint>

#include "support/capsule_horse_model.h"
#include "support/cleaning_accuracy.h"
#include "varen/cleaning/box_postclean.h"
#include "varen/cleaning/clean_scan.h"
#include "varen/tools/geometry/scene_mesh.h"

namespace varen::cleaning {
namespace {

using testing::CleaningTally;
using testing::SimulatedFrame;

struct Fixture {
  model::BodyModel model = testing::make_capsule_horse_model(16);
  std::vector<SimulatedFrame> frames;
  std::vector<CleanResult> cleaned;
};

Fixture make_fixture(long long points_per_frame, std::uint64_t seed, int resample_points) {
  Fixture result;
  testing::SimulatedFrameSpec spec;
  spec.sequences = 4;
  spec.frames_per_sequence = 1;
  spec.phase_offset = 0.5;
  spec.points_per_frame = points_per_frame;
  spec.seed = seed;
  result.frames = testing::simulate_frames(result.model, tools::read_motions(tools::default_motions_path()), spec);
  for (const SimulatedFrame& frame : result.frames) {
    CleanOptions options;
    options.threads = 2;
    options.resample.points = resample_points;
    result.cleaned.push_back(clean_scan(frame.raw, options));
  }
  return result;
}

const Fixture& fixture() {
  static const Fixture f = make_fixture(200000, 6, 20000);
  return f;
}

// The density of the example dataset (tools/scripts/make-example-data.sh: 60k raw points a frame), where
// a handler's leg can lose its voxel link to the torso and the outlier filter's spread is the
// horse's own. Seed 1 also places a handler whose hand comes within a short rope of the head.
const Fixture& sparse_fixture() {
  static const Fixture f = make_fixture(60000, 1, 5000);
  return f;
}

CleaningTally cleaning_tally(const Fixture& f) {
  CleaningTally total;
  for (std::size_t k = 0; k < f.frames.size(); ++k) {
    total.add(testing::tally_kept(f.frames[k], testing::horse_point_parts(f.frames[k], f.model),
                                  testing::kept_by_cleaning(f.cleaned[k])));
  }
  return total;
}

PostcleanOptions shipped_postclean_options() {
  PostcleanOptions options = read_postclean_config(default_postclean_config_path());
  options.threads = 2;
  return options;
}

TEST(SimulatedCleaning, RemovesFloorHandlerAndRopeAndKeepsTheHorsesThinParts) {
  const CleaningTally total = cleaning_tally(fixture());
  ASSERT_GT(total.handler.total, 1000);
  ASSERT_GT(total.rope.total, 100);
  ASSERT_GT(total.ears.total, 100);
  testing::expect_cleaning_targets(total);
}

TEST(SimulatedCleaning, MeetsTheTargetsAtTheExampleDatasetsDensity) {
  const CleaningTally total = cleaning_tally(sparse_fixture());
  ASSERT_GT(total.handler.total, 1000);
  ASSERT_GT(total.rope.total, 100);
  ASSERT_GT(total.hooves.total, 100);
  testing::expect_cleaning_targets(total);
}

// Input: every point but the floor, as if the cleaning had kept the handler and rope whole, so
// that there is much for the boxes to remove.
TEST(SimulatedPostclean, BoxesDropTheHandlerAndRopeAndKeepTheHorse) {
  const Fixture& f = fixture();
  CleaningTally total;
  for (const SimulatedFrame& frame : f.frames) {
    std::vector<unsigned char> input(static_cast<std::size_t>(frame.capture.size()));
    for (std::size_t i = 0; i < input.size(); ++i)
      input[i] =
          frame.capture.labels[static_cast<Eigen::Index>(i)] != static_cast<std::uint8_t>(tools::PointLabel::Floor);
    total.add(testing::postclean_tally(frame, f.model, input, shipped_postclean_options()));
  }
  EXPECT_GE(testing::handler_and_rope_removed(total), 0.99);
  EXPECT_GE(total.horse.kept_fraction(), 0.995);
}

TEST(SimulatedPostclean, KeepsTheCleanedHorseAndDoesNotFlagTheTrueRegistration) {
  const Fixture& f = fixture();
  CleaningTally total;
  for (std::size_t k = 0; k < f.frames.size(); ++k) {
    PostcleanResult result;
    total.add(testing::postclean_tally(f.frames[k], f.model, testing::kept_by_cleaning(f.cleaned[k]),
                                       shipped_postclean_options(), &result));
    EXPECT_FALSE(result.flagged) << f.frames[k].name << ": " << result.flag_reason;
  }
  EXPECT_GE(total.horse.kept_fraction(), 0.995);
}

TEST(SimulatedPostclean, FlagsARegistrationThatMissesTheScan) {
  const Fixture& f = fixture();
  const SimulatedFrame& frame = f.frames[0];
  std::vector<int> raw_index;
  const model::PointCloud cleaned = testing::raw_subset(frame, testing::kept_by_cleaning(f.cleaned[0]), raw_index);
  // The head turned away by 30 degrees about the neck: its points lie far from the mesh.
  model::TriangleMesh wrong = frame.horse;
  const Eigen::Vector3d pivot = wrong.vertices.row(f.model.parts.at("Head")[0]).transpose();
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (const char* part : {"Head", "Mouth", "LEar", "REar"})
    for (int v : f.model.parts.at(part))
      wrong.vertices.row(v) = (pivot + turn * (wrong.vertices.row(v).transpose() - pivot)).transpose();
  const PostcleanResult truth = postclean_scan(cleaned, frame.horse, f.model, shipped_postclean_options());
  const PostcleanResult result = postclean_scan(cleaned, wrong, f.model, shipped_postclean_options());
  EXPECT_FALSE(truth.flagged);
  EXPECT_TRUE(result.flagged);
  EXPECT_GT(result.max_distance, shipped_postclean_options().max_distance_threshold);
  EXPECT_NE(result.flag_reason.find("threshold"), std::string::npos);
}

}  // namespace
}  // namespace varen::cleaning

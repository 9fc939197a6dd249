#include "support/cleaning_accuracy.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "varen/tools/geometry/scene_mesh.h"

namespace varen::testing {

const std::vector<std::string> kEarParts = {"LEar", "REar"};
const std::vector<std::string> kTailParts = {"Tail1", "Tail2", "Tail3", "Tail4", "Tail5"};
const std::vector<std::string> kHoofParts = {"LFToe", "RFToe", "LBToe", "RBToe"};

void CleaningTally::add(const CleaningTally& other) {
  for (auto [mine, theirs] : {std::pair{&floor, &other.floor},
                              {&handler, &other.handler},
                              {&rope, &other.rope},
                              {&outlier, &other.outlier},
                              {&horse, &other.horse},
                              {&ears, &other.ears},
                              {&tail, &other.tail},
                              {&hooves, &other.hooves}}) {
    mine->total += theirs->total;
    mine->kept += theirs->kept;
  }
}

namespace {

bool in(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

CleaningTally tally_kept(const SimulatedFrame& frame, const std::vector<std::string>& point_parts,
                         const std::vector<unsigned char>& kept, const std::vector<unsigned char>& considered) {
  using tools::PointLabel;
  CleaningTally tally;
  for (Eigen::Index i = 0; i < frame.capture.size(); ++i) {
    const auto index = static_cast<std::size_t>(i);
    if (!considered.empty() && !considered[index]) continue;
    const bool was_kept = kept[index] != 0;
    switch (static_cast<PointLabel>(frame.capture.labels[i])) {
      case PointLabel::Floor:
        tally.floor.add(was_kept);
        break;
      case PointLabel::Handler:
        tally.handler.add(was_kept);
        break;
      case PointLabel::Rope:
        tally.rope.add(was_kept);
        break;
      case PointLabel::Outlier:
        tally.outlier.add(was_kept);
        break;
      case PointLabel::Horse: {
        tally.horse.add(was_kept);
        const std::string& part = point_parts[index];
        if (in(kEarParts, part)) tally.ears.add(was_kept);
        if (in(kTailParts, part)) tally.tail.add(was_kept);
        if (in(kHoofParts, part)) tally.hooves.add(was_kept);
        break;
      }
    }
  }
  return tally;
}

double handler_and_rope_removed(const CleaningTally& tally) {
  const long long total = tally.handler.total + tally.rope.total;
  return total == 0 ? 1.0 : 1.0 - static_cast<double>(tally.handler.kept + tally.rope.kept) / total;
}

void expect_cleaning_targets(const CleaningTally& tally) {
  EXPECT_GE(tally.floor.removed_fraction(), 0.995);
  EXPECT_GE(tally.handler.removed_fraction(), 0.995);
  EXPECT_GE(tally.rope.removed_fraction(), 0.995);
  EXPECT_GE(tally.horse.kept_fraction(), 0.99);
  EXPECT_GE(tally.ears.kept_fraction(), 0.97);
  EXPECT_GE(tally.tail.kept_fraction(), 0.97);
  EXPECT_GE(tally.hooves.kept_fraction(), 0.97);
}

std::vector<unsigned char> kept_by_cleaning(const cleaning::CleanResult& result) {
  std::vector<unsigned char> kept(result.fate.size());
  for (std::size_t i = 0; i < kept.size(); ++i) kept[i] = result.fate[i] == cleaning::PointFate::Kept;
  return kept;
}

model::PointCloud raw_subset(const SimulatedFrame& frame, const std::vector<unsigned char>& mask,
                             std::vector<int>& raw_index) {
  raw_index.clear();
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) raw_index.push_back(static_cast<int>(i));
  model::PointCloud cloud;
  cloud.points.resize(static_cast<Eigen::Index>(raw_index.size()), 3);
  for (std::size_t k = 0; k < raw_index.size(); ++k)
    cloud.points.row(static_cast<Eigen::Index>(k)) = frame.raw.points.row(raw_index[k]);
  return cloud;
}

CleaningTally postclean_tally(const SimulatedFrame& frame, const model::BodyModel& model,
                              const std::vector<unsigned char>& input, const cleaning::PostcleanOptions& options,
                              cleaning::PostcleanResult* result, const model::TriangleMesh* registration) {
  std::vector<int> raw_index;
  cleaning::PostcleanResult cleaned = cleaning::postclean_scan(
      raw_subset(frame, input, raw_index), registration ? *registration : frame.horse, model, options);
  std::vector<unsigned char> kept(input.size(), 0);
  for (int k : cleaned.kept) kept[static_cast<std::size_t>(raw_index[static_cast<std::size_t>(k)])] = 1;
  if (result) *result = std::move(cleaned);
  return tally_kept(frame, horse_point_parts(frame, model), kept, input);
}

}  // namespace varen::testing

#pragma once
// Counting what a cleaning did to the labelled points of simulated frames, against the targets
// of the cleaning and the post-cleaning (floor, handler and rope removed; horse, ears, tail and
// hooves kept).

#include <string>
#include <vector>

#include "support/simulated_frames.h"
#include "varen/cleaning/box_postclean.h"
#include "varen/cleaning/clean_scan.h"

namespace varen::testing {

// A share of points: how many there were and how many the step kept.
struct KeptCount {
  long long total = 0;
  long long kept = 0;
  double kept_fraction() const { return total == 0 ? 1.0 : static_cast<double>(kept) / total; }
  double removed_fraction() const { return 1.0 - kept_fraction(); }
  void add(bool was_kept) {
    ++total;
    kept += was_kept ? 1 : 0;
  }
};

struct CleaningTally {
  KeptCount floor, handler, rope, outlier, horse, ears, tail, hooves;
  void add(const CleaningTally& other);
};

// Part names of the attributed groups (BodyModel::parts).
extern const std::vector<std::string> kEarParts;
extern const std::vector<std::string> kTailParts;
extern const std::vector<std::string> kHoofParts;

// Tallies the raw points of `frame` with kept[i] != 0 for the points the step kept. Only the
// points with considered[i] != 0 count (all when `considered` is empty): a later step is judged
// on what reached it.
CleaningTally tally_kept(const SimulatedFrame& frame, const std::vector<std::string>& point_parts,
                         const std::vector<unsigned char>& kept, const std::vector<unsigned char>& considered = {});

// Share of the handler and rope points together that the step removed (1 when there were none).
double handler_and_rope_removed(const CleaningTally& tally);

// The cleaning targets as GoogleTest expectations: floor, handler and rope each removed
// >= 99.5%; horse kept >= 99.0%; ears, tail and hooves each kept >= 97%.
void expect_cleaning_targets(const CleaningTally& tally);

// Per raw point: 1 when clean_scan kept it (before resampling).
std::vector<unsigned char> kept_by_cleaning(const cleaning::CleanResult& result);

// The raw points with mask[i] set; raw_index receives the raw index of each.
model::PointCloud raw_subset(const SimulatedFrame& frame, const std::vector<unsigned char>& mask,
                             std::vector<int>& raw_index);

// Post-cleans the raw points in `input` with `registration` (default: the frame's ground-truth
// mesh) and tallies what it kept of them. `result` (may be null) receives the post-cleaning result.
CleaningTally postclean_tally(const SimulatedFrame& frame, const model::BodyModel& model,
                              const std::vector<unsigned char>& input, const cleaning::PostcleanOptions& options,
                              cleaning::PostcleanResult* result = nullptr,
                              const model::TriangleMesh* registration = nullptr);

}  // namespace varen::testing

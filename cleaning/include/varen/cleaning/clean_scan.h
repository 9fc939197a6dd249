#pragma once
// The whole cleaning of one raw frame (paper section 3.2): sanity checks -> floor -> horse
// cluster -> handler and lead rope -> statistical outliers -> even resampling to N points ->
// normals. Each step is its own function (floor_removal.h, clustering.h, handler_removal.h,
// outlier_removal.h, resampling.h, normal_estimation.h); this chains them and keeps track of
// what happened to every raw point.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "varen/cleaning/clustering.h"
#include "varen/cleaning/floor_removal.h"
#include "varen/cleaning/handler_removal.h"
#include "varen/cleaning/normal_estimation.h"
#include "varen/cleaning/outlier_removal.h"
#include "varen/cleaning/resampling.h"
#include "varen/model/io/units.h"
#include "varen/model/point_cloud.h"

namespace varen::cleaning {

struct CleanOptions {
  FloorOptions floor;
  ClusterOptions clusters;
  HandlerOptions handler;
  OutlierOptions outliers;
  ResampleOptions resample;
  NormalOptions normals;
  // A previous registration of the same sequence (scan frame, metres): decides which points
  // belong to the horse where geometry alone is ambiguous. Empty: geometry only.
  std::optional<PriorSurface> prior;
  // Plausible bounding-box diagonal of a raw frame (metres). A frame outside it was almost
  // surely read in the wrong units (millimetres as metres gives kilometres).
  double min_scan_extent = 0.3;
  double max_scan_extent = 20.0;
  // Units the scan was read in. An extent outside the plausible range is blamed on the units only
  // when the other units would give a plausible one: too large read as metres, too small read as
  // millimetres. Otherwise (e.g. all points in one spot) the scan itself is at fault.
  model::Units units = model::Units::Auto;
  // Threads of the steps that run in parallel (handler removal, normals); <= 0: all cores.
  int threads = 0;
  // Name used in error messages (the input file).
  std::string source;
};

// What became of a raw point.
enum class PointFate : std::uint8_t {
  Kept,           // in the cleaned horse (before resampling)
  Floor,          // on the floor plane's band
  BelowFloor,     // under the floor's band
  OtherCluster,   // in a cluster other than the horse's
  Handler,        // the handler, a body joined by a rope
  Rope,           // a bridge between the horse and a body, or its stub
  Detached,       // a piece of the horse's cluster linked to neither horse nor body, far from the horse
  PriorMismatch,  // farther than the prior margin from the prior surface
  Outlier,        // statistical outlier
};

// "kept", "floor", "below_floor", "other_cluster", "handler", "rope", "detached", "prior_mismatch",
// "outlier".
const char* point_fate_name(PointFate fate);

struct CleanResult {
  model::PointCloud cloud;          // options.resample.points points (fewer only with allow_fewer), with normals.
  std::vector<int> source_indices;  // Raw index of each point of `cloud`.
  std::vector<PointFate> fate;      // Per raw point.
  FloorResult floor;
  ClusterResult clusters;
  HandlerResult handler;
  OutlierResult outliers;
  ResampleResult resample;
  bool normals_estimated = false;  // false: the raw scan's normals were kept.
  double normals_seconds = 0.0;
  // Conditions a user should know about that did not stop the cleaning, as short keys with a
  // sentence each, e.g. {"no_floor", "largest plane holds 2% ..."}.
  std::vector<std::pair<std::string, std::string>> warnings;
  double seconds = 0.0;
  int raw_points = 0;
  int horse_points = 0;  // Raw points kept before resampling.
};

// Cleans one raw frame. Throws varen::Error naming options.source when: the scan is empty; a
// coordinate is NaN or infinite; its extent is implausible (varen::OptionError on "units" when
// options.units could be the cause, see CleanOptions::units); fewer points than
// requested lie above the floor (an all-floor scan) or remain at the end, unless
// options.resample.allow_fewer; or no cluster has a horse's size. A scan without a floor is cleaned without that step and carries a "no_floor" warning.
CleanResult clean_scan(const model::PointCloud& raw, const CleanOptions& options = {});

}  // namespace varen::cleaning

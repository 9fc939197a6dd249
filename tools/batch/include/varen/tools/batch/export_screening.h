#pragma once
// Which registered frames go into the training export (alignments.npz) and why the others stay
// out. A frame is measured against its cleaned scan (before post-cleaning: the post-cleaning keeps
// only what lies near the registration, so it cannot show what the registration missed):
// the share of the cleaned scan's points farther than `far_point_distance` from the model fit
// (the posed model of the exported params) says how much of the horse the fit did not reach.
// A wrong head pose leaves the head's points (about 8 % of a horse) centimetres away; a good fit
// leaves only scanner outliers that far. Frames carrying a withheld flag stay in the output tree
// (params, meshes, metrics) but out of alignments.npz, with the flags as the reason in
// summary.csv.
//
// Frames: the scan and the mesh share one frame (the scan's, metres).

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::tools {

// The flag of a fit that leaves too much of the cleaned scan unreached.
inline constexpr const char* kFitMissesScanFlag = "fit_misses_scan";
// The flag of a frame whose post-cleaning kept fewer points than an export row holds.
inline constexpr const char* kTooFewPointsFlag = "too_few_points";

struct ExportScreening {
  // A cleaned scan point farther than this (metres) from the model fit is one the fit did not
  // reach. Above the scan noise (1.5 mm) and a good tracked fit's p95 scan-to-mesh (under 4 mm
  // on the example data); below what a misplaced head or a missing limb leaves (centimetres).
  double far_point_distance = 0.02;
  // A frame whose share of such points exceeds this is flagged kFitMissesScanFlag. Good fits
  // leave 0-0.035 % that far (scanner outliers; the example run), the foreign-horse prototypes
  // 20-32 % (docs/BENCHMARKS.md, "The fit-reach flag"); a head, the smallest part a wrong pose
  // moves as a whole, is about 8 % of a horse's points.
  double max_far_fraction = 0.03;
  // Frames carrying any of these flags are withheld from the export.
  std::vector<std::string> withheld_flags = {"missing_part", "scan_far_from_mesh", kFitMissesScanFlag,
                                             kTooFewPointsFlag};
  // Export the flagged frames anyway (kTooFewPointsFlag frames stay out: they cannot fill a row
  // of alignments.npz's fixed size).
  bool export_flagged = false;
};

// How much of a scan a registered surface reaches.
struct FitReach {
  double far_point_distance = 0.0;  // Metres: the threshold measured.
  int points = 0;                   // Scan points measured.
  int far_points = 0;               // Of those, farther than far_point_distance from the surface.
  double far_fraction = 0.0;        // far_points / points (0 for an empty scan).
};

// The share of `scan` farther than `far_point_distance` (metres) from the surface (`vertices`
// V x 3 metres, `faces` F x 3). Point to triangle distances; `threads` <= 0: all cores. Throws
// varen::Error when the mesh has no faces.
FitReach fit_reach(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces, const model::PointCloud& scan,
                   double far_point_distance, int threads);

// {"far_point_mm", "points", "far_points", "far_fraction"} (metrics.json "fit_reach").
nlohmann::json fit_reach_json(const FitReach& reach);

// The flags of `flags` that keep a frame out of the export under `screening`, in `flags` order;
// empty: the frame is exported.
std::vector<std::string> withhold_reasons(const std::vector<std::string>& flags, const ExportScreening& screening);

}  // namespace varen::tools

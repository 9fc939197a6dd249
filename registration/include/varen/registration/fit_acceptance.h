#pragma once
// When a finished model fit counts as failed: its parameters or distances are not finite, its
// surface is far from the scan, or its landmark vertices end far from their annotations. The
// bounds belong to the schedule that made the fit ("acceptance" in share/configs/prototype.json
// and tracking.json; registration/schedule.h), so `varen fit`, `varen track` and `varen register`
// refuse the same fits: fit and track exit non-zero without writing them, register fails the item.

#include <string>

#include "varen/registration/model_fit.h"

namespace varen::registration {

struct FitAcceptance {
  // Mean scan-to-mesh distance (FitMetrics::scan_to_mesh) above which the fit has diverged (mm).
  // Well-fitted frames sit at 1-2 mm, horses the shape space does not reach at 10-40 mm; a fit
  // turned around, or pulled off by landmarks in the wrong units, is hundreds of mm or more off.
  double max_scan_to_mesh_mm = 150.0;
  // Largest distance of a landmark vertex from its annotation (FitMetrics::landmark_distance_mm)
  // above which the annotations and the fit disagree (mm): landmarks of another scan, swapped
  // sides, or a fit that ignored them.
  double max_landmark_distance_mm = 100.0;
};

// Empty when `result` is accepted, else one line saying why, with the figure and the bound, and
// naming `source` (the file the bounds came from):
//   "mean scan-to-mesh distance 457012.3 mm exceeds acceptance.max_scan_to_mesh_mm 150 (prototype.json)"
//   "landmark 'tail_tip' ends 312.4 mm from its annotation, beyond acceptance.max_landmark_distance_mm 100 (...)"
// `result.metrics` must have been computed (FitOptions::compute_metrics).
std::string fit_rejection(const FitResult& result, const FitAcceptance& acceptance, const std::string& source);

}  // namespace varen::registration

#pragma once
// Normals for points that have none (PCL's computePointNormal: the smallest principal direction
// of the `neighbours` nearest points of a reference surface).
//
// Orientation: a raw scan carries no camera positions, so each normal is turned to point away
// from the centroid of the reference points around it (about `orientation_radius`, measured on
// a coarse grid): on a curved, closed-ish body such as a horse that centroid lies inside.

#include <vector>

#include "varen/model/point_cloud.h"

namespace varen::cleaning {

struct NormalOptions {
  // Nearest reference points used per normal. About 2 rings of the reference's sampling.
  int neighbours = 12;
  // Radius (metres) of the centroid used for orientation. Larger than the body's local thickness
  // would make the centroid sit inside less often on legs; smaller fails on flat flanks.
  double orientation_radius = 0.12;
};

// Unit normals at `points.points` estimated from `surface` (a denser cloud of the same surface,
// e.g. the cleaned scan before resampling; `points` itself works too). Returns N x 3 unit
// normals; where the neighbourhood is degenerate (collinear points) the normal is the
// orientation direction itself. `threads`: model::resolve_threads (<= 0: all cores). Throws
// varen::Error when `surface` has fewer than 3 points.
Eigen::MatrixX3d estimate_normals(const model::PointCloud& points, const model::PointCloud& surface,
                                  const NormalOptions& options = {}, int threads = 0);

}  // namespace varen::cleaning

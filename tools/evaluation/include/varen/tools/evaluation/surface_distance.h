#pragma once
// Accuracy of a registration against a true mesh of any topology: distances between the two
// surfaces, both ways, without vertex correspondence (docs/FORMATS.md "Evaluation outputs").
//
//  - registration to truth: each registered vertex to its closest point on the true triangles;
//  - truth to registration: area-uniform samples of the true surface to their closest point on
//    the registered triangles. This direction sees what the first misses: a registration that
//    covers only part of the true surface (a leg folded into the body) is close to the truth
//    everywhere it is, but the uncovered true surface is far from it.
//
// Both are point to triangle (CGAL AABB tree, registration/correspondences.h). Over the whole
// registration and over the evaluation subset (vertex ids of the registration): a registered
// vertex counts when it is in the subset; a true sample counts when its closest registered
// triangle has all three corners in the subset (the rule scan-to-mesh uses, evaluation.h).
// And, given the scan, over the true surface the scan saw: the true samples with a scan point
// within the radius, and the registered vertices whose closest true point has one (so a vertex
// far off a seen part counts, whatever its distance to the scan). A scanner never sees the belly
// between the legs or the inner thighs; there a registration can only guess, so the figures apart
// tell how well it follows the data from how well it guesses what the data does not show.
// Input in metres, statistics in millimetres.

#include <Eigen/Core>
#include <vector>

#include "varen/model/mesh.h"
#include "varen/registration/fit_metrics.h"

namespace varen::tools {

struct SurfaceDistanceOptions {
  // Area of true surface per sample (square metres). 100 mm^2 (samples about 10 mm apart) gives
  // about 65000 samples on a horse (~6.5 m^2); on the example horses their mean, median and p95
  // are within 0.005 mm of those of 25 mm^2 samples at a third of the time (the maximum, one
  // sample, can be a few tenths of a mm lower). Finer finds narrower misfits.
  double sample_area = 100e-6;
  // Seed of the sampling: the same mesh and seed give the same samples.
  unsigned seed = 0;
};

// Area-uniform samples of `mesh`'s surface (cleaning::sample_mesh_surface), round(area /
// sample_area) of them (at least one): S x 3 in metres. Throws varen::Error when the mesh has no
// faces, zero area, or options.sample_area is not positive.
Eigen::MatrixX3d surface_samples(const model::TriangleMesh& mesh, const SurfaceDistanceOptions& options = {});

// The two directions, each over the whole surface, over the evaluation subset and over what the
// scan saw (mm).
struct SurfaceDistance {
  registration::DistanceStats to_truth;           // Every registered vertex to the true surface.
  registration::DistanceStats to_truth_subset;    // The subset vertices.
  registration::DistanceStats to_truth_seen;      // Vertices closest to seen true surface (count 0: no scan).
  registration::DistanceStats from_truth;         // Every true sample to the registered surface.
  registration::DistanceStats from_truth_subset;  // Samples whose closest registered triangle is in the subset.
  registration::DistanceStats from_truth_seen;    // The true samples the scan saw (count 0: no scan).
};

// The scan a true surface point counts as seen by: one of its points within `radius`.
struct SeenByScan {
  Eigen::MatrixX3d scan;  // N x 3 (metres, the meshes' frame); empty: no seen statistics.
  double radius = 0.01;   // Metres (EvaluationOptions::coverage_radius).
};

// `registered` (metres, with faces) against `truth` (metres, with faces, any topology) and the
// truth's samples `truth_samples` (S x 3, from surface_samples; computed once and shared by the
// model fit and the refined mesh), over the ascending registered vertex ids `subset` and what
// `seen.scan` saw. Throws varen::Error when either mesh has no faces, there are no samples, a
// subset id is outside `registered`, or the scan is given and `seen.radius` is not positive.
SurfaceDistance surface_distance(const model::TriangleMesh& registered, const model::TriangleMesh& truth,
                                 const Eigen::MatrixX3d& truth_samples, const std::vector<int>& subset,
                                 const SeenByScan& seen = {});

}  // namespace varen::tools

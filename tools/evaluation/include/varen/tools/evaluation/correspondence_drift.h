#pragma once
// Correspondence drift along a sequence: does a registered vertex stay on the same point of the
// horse? Without vertex correspondence to the truth, the surface distance (surface_distance.h)
// cannot see a registration that slides along the body while staying on its surface; drift can,
// because the true mesh keeps its own topology along a sequence.
//
// Each registered vertex of the reference frame (the sequence's first measured frame) is located
// on that frame's true surface (closest point: a true triangle and barycentric coordinates). At
// frame t the same barycentric point of the same true triangle is where the vertex should be;
// drift is its distance to the registered vertex at t. At the reference frame drift is the
// registration's distance to the true surface; it grows when the registration slides.
// Input in metres, statistics in millimetres.

#include <Eigen/Core>
#include <vector>

#include "varen/registration/correspondences.h"
#include "varen/registration/fit_metrics.h"

namespace varen::tools {

// Registered vertices located on a true surface: point r is the closest true surface point of
// vertex `vertices[r]`; `true_vertex_count` is the true mesh's vertex count (its topology, with
// the faces the corners come from).
struct SurfaceAnchors {
  std::vector<int> vertices;                       // Registered vertex ids, as given.
  std::vector<registration::SurfacePoint> points;  // True corners and barycentric coordinates.
  int true_vertex_count = 0;
};

// Locates the rows `vertices` of `registered` (V x 3, metres) on the true mesh (`true_vertices`
// T x 3, `true_faces` F x 3). Throws varen::Error when the true mesh has no faces or a vertex id
// is outside `registered`.
SurfaceAnchors locate_on_surface(const Eigen::MatrixX3d& registered, const std::vector<int>& vertices,
                                 const Eigen::MatrixX3d& true_vertices, const Eigen::MatrixX3i& true_faces);

// Drift at one frame: |anchored true point at t - registered vertex at t| over the anchors'
// vertices (mm). `true_vertices` (T x 3) is the true mesh at t in the reference's topology;
// `registered` (V x 3) the registration at t. Throws varen::Error when `true_vertices` does not
// have anchors.true_vertex_count rows or an anchored vertex id is outside `registered`.
registration::DistanceStats correspondence_drift(const SurfaceAnchors& anchors, const Eigen::MatrixX3d& true_vertices,
                                                 const Eigen::MatrixX3d& registered);

}  // namespace varen::tools

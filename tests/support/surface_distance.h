#pragma once
// Surface distance between meshes of different topologies, for ground truth that is not a model
// instance (the foreign horses): point-to-triangle distances through the CGAL AABB tree of
// registration::closest_surface_points, both ways. Metres in, millimetres out.

#include <Eigen/Core>

#include "varen/model/mesh.h"

namespace varen::testing {

struct SurfaceDistance {
  double mean_mm = 0.0;
  double p95_mm = 0.0;
  double max_mm = 0.0;
  long long points = 0;
};

// Distances of `points` (N x 3, metres) to the triangles of `surface`.
SurfaceDistance points_to_surface(const Eigen::MatrixX3d& points, const model::TriangleMesh& surface);

// `count` points on `mesh`, area-weighted and deterministic (a fixed stratified pattern per face).
Eigen::MatrixX3d sample_surface(const model::TriangleMesh& mesh, int count);

struct TwoWayDistance {
  SurfaceDistance registration_to_truth;  // Registered vertices to the true surface.
  SurfaceDistance truth_to_registration;  // Samples of the true surface to the registered one.
};

// `samples` true-surface points (0: as many as the truth has vertices).
TwoWayDistance two_way_surface_distance(const model::TriangleMesh& registration, const model::TriangleMesh& truth,
                                        int samples = 0);

}  // namespace varen::testing

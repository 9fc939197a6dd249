#include "varen/tools/evaluation/surface_distance.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/model/mesh_area.h"
#include "varen/registration/correspondences.h"

namespace varen::tools {
namespace {

// True for the rows of `points` with a point of `seen.scan` within `seen.radius`.
std::vector<bool> within(const SeenByScan& seen, const Eigen::MatrixX3d& points) {
  const registration::ScanIndex index(seen.scan, Eigen::MatrixX3d());
  std::vector<int> rows;
  std::vector<double> distances;
  index.nearest(points, rows, distances);
  std::vector<bool> near(distances.size());
  for (size_t i = 0; i < distances.size(); ++i) near[i] = distances[i] <= seen.radius;
  return near;
}

}  // namespace

Eigen::MatrixX3d surface_samples(const model::TriangleMesh& mesh, const SurfaceDistanceOptions& options) {
  if (!(options.sample_area > 0.0))
    throw Error("surface_samples: SurfaceDistanceOptions::sample_area must be > 0 square metres, got " +
                std::to_string(options.sample_area));
  if (mesh.num_faces() == 0) throw Error("surface_samples: the mesh has no faces");
  const double area = model::surface_area(mesh);
  if (!(area > 0.0)) throw Error("surface_samples: the mesh has zero area");
  const double count = std::max(1.0, std::round(area / options.sample_area));
  return cleaning::sample_mesh_surface(mesh, static_cast<int>(count), options.seed).points;
}

SurfaceDistance surface_distance(const model::TriangleMesh& registered, const model::TriangleMesh& truth,
                                 const Eigen::MatrixX3d& truth_samples, const std::vector<int>& subset,
                                 const SeenByScan& seen) {
  if (registered.num_faces() == 0) throw Error("surface_distance: the registered mesh has no faces");
  if (truth.num_faces() == 0) throw Error("surface_distance: the true mesh has no faces");
  if (truth_samples.rows() == 0) throw Error("surface_distance: the true surface has no samples");
  const bool seen_known = seen.scan.rows() > 0;
  if (seen_known && !(seen.radius > 0.0))
    throw Error("surface_distance: the radius of what the scan saw must be > 0 metres, got " +
                std::to_string(seen.radius));
  std::vector<bool> in_subset(static_cast<size_t>(registered.num_vertices()), false);
  for (int v : subset) {
    if (v < 0 || v >= registered.num_vertices())
      throw Error("surface_distance: evaluation vertex " + std::to_string(v) + " is outside the registered mesh's " +
                  std::to_string(registered.num_vertices()) + " vertices");
    in_subset[static_cast<size_t>(v)] = true;
  }

  const std::vector<registration::SurfacePoint> closest_true =
      registration::closest_surface_points(truth.vertices, truth.faces, registered.vertices);
  std::vector<bool> vertex_seen, sample_seen;
  if (seen_known) {
    Eigen::MatrixX3d true_points(static_cast<Eigen::Index>(closest_true.size()), 3);
    for (size_t i = 0; i < closest_true.size(); ++i) {
      const registration::SurfacePoint& p = closest_true[i];
      true_points.row(static_cast<Eigen::Index>(i)) = p.barycentric[0] * truth.vertices.row(p.corners[0]) +
                                                      p.barycentric[1] * truth.vertices.row(p.corners[1]) +
                                                      p.barycentric[2] * truth.vertices.row(p.corners[2]);
    }
    vertex_seen = within(seen, true_points);
    sample_seen = within(seen, truth_samples);
  }
  std::vector<double> to_truth, to_truth_subset, to_truth_seen;
  for (const registration::SurfacePoint& p : closest_true) {
    to_truth.push_back(p.distance);
    if (in_subset[static_cast<size_t>(p.scan_point)]) to_truth_subset.push_back(p.distance);
    if (seen_known && vertex_seen[static_cast<size_t>(p.scan_point)]) to_truth_seen.push_back(p.distance);
  }
  std::vector<double> from_truth, from_truth_subset, from_truth_seen;
  for (const registration::SurfacePoint& p :
       registration::closest_surface_points(registered.vertices, registered.faces, truth_samples)) {
    from_truth.push_back(p.distance);
    if (seen_known && sample_seen[static_cast<size_t>(p.scan_point)]) from_truth_seen.push_back(p.distance);
    if (in_subset[static_cast<size_t>(p.corners(0))] && in_subset[static_cast<size_t>(p.corners(1))] &&
        in_subset[static_cast<size_t>(p.corners(2))]) {
      from_truth_subset.push_back(p.distance);
    }
  }
  SurfaceDistance result;
  result.to_truth = registration::distance_stats_mm(std::move(to_truth));
  result.to_truth_subset = registration::distance_stats_mm(std::move(to_truth_subset));
  result.from_truth = registration::distance_stats_mm(std::move(from_truth));
  result.from_truth_subset = registration::distance_stats_mm(std::move(from_truth_subset));
  result.to_truth_seen = registration::distance_stats_mm(std::move(to_truth_seen));
  result.from_truth_seen = registration::distance_stats_mm(std::move(from_truth_seen));
  return result;
}

}  // namespace varen::tools

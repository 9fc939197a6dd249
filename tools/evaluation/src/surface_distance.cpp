#include "varen/tools/evaluation/surface_distance.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "varen/cleaning/surface_sampling.h"
#include "varen/model/error.h"
#include "varen/model/mesh_area.h"
#include "varen/registration/correspondences.h"

namespace varen::tools {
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
                                 const Eigen::MatrixX3d& truth_samples, const std::vector<int>& subset) {
  if (registered.num_faces() == 0) throw Error("surface_distance: the registered mesh has no faces");
  if (truth.num_faces() == 0) throw Error("surface_distance: the true mesh has no faces");
  if (truth_samples.rows() == 0) throw Error("surface_distance: the true surface has no samples");
  std::vector<bool> in_subset(static_cast<size_t>(registered.num_vertices()), false);
  for (int v : subset) {
    if (v < 0 || v >= registered.num_vertices())
      throw Error("surface_distance: evaluation vertex " + std::to_string(v) + " is outside the registered mesh's " +
                  std::to_string(registered.num_vertices()) + " vertices");
    in_subset[static_cast<size_t>(v)] = true;
  }

  std::vector<double> to_truth, to_truth_subset;
  for (const registration::SurfacePoint& p :
       registration::closest_surface_points(truth.vertices, truth.faces, registered.vertices)) {
    to_truth.push_back(p.distance);
    if (in_subset[static_cast<size_t>(p.scan_point)]) to_truth_subset.push_back(p.distance);
  }
  std::vector<double> from_truth, from_truth_subset;
  for (const registration::SurfacePoint& p :
       registration::closest_surface_points(registered.vertices, registered.faces, truth_samples)) {
    from_truth.push_back(p.distance);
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
  return result;
}

}  // namespace varen::tools

#pragma once
// How far a fitted surface is from its scan: distance statistics both ways, in millimetres.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/model/point_cloud.h"
#include "varen/registration/landmarks.h"

namespace varen::registration {

// Distance statistics in millimetres.
struct DistanceStats {
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
  int count = 0;
};

// Mean, median, 95th percentile and max of `metres`, in millimetres (all zero when empty).
DistanceStats distance_stats_mm(std::vector<double> metres);
// The same of the lengths of the rows of `displacements` (N x 3, metres).
DistanceStats displacement_stats_mm(const Eigen::MatrixX3d& displacements);

struct FitMetrics {
  DistanceStats scan_to_mesh;  // Every scan point to the posed full-resolution surface.
  DistanceStats mesh_to_scan;  // Every full-resolution vertex to its nearest scan point.
  // Landmark name -> distance of the model's landmark vertex from its annotation (mm); empty when
  // the fit had no landmarks.
  std::map<std::string, double> landmark_distance_mm;
};

// Scan-to-mesh and mesh-to-scan distances of `params` on the full-resolution mesh, and the
// distance of each of `landmarks` from its landmark vertex. Throws varen::Error for a landmark
// name that is not one of the model's.
// The closest points run on `threads` threads (model::resolve_threads); the metrics do not depend on it.
FitMetrics fit_metrics(const model::BodyModel& model, const model::Params& params, const model::PointCloud& scan,
                       const Landmarks& landmarks = {},
                       model::PoseCorrectives correctives = model::PoseCorrectives::Auto, int threads = 1);
// The same distances for any mesh (`vertices` V x 3, `faces` F x 3), e.g. a refined registration.
FitMetrics surface_metrics(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                           const model::PointCloud& scan, int threads = 1);

}  // namespace varen::registration

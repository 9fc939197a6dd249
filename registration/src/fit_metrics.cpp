#include <algorithm>

#include "varen/registration/correspondences.h"
#include "varen/registration/fit_metrics.h"

namespace varen::registration {

DistanceStats displacement_stats_mm(const Eigen::MatrixX3d& displacements) {
  const Eigen::VectorXd lengths = displacements.rowwise().norm();
  return distance_stats_mm(std::vector<double>(lengths.data(), lengths.data() + lengths.size()));
}

DistanceStats distance_stats_mm(std::vector<double> metres) {
  DistanceStats s;
  s.count = static_cast<int>(metres.size());
  if (metres.empty()) return s;
  std::sort(metres.begin(), metres.end());
  double sum = 0.0;
  for (double d : metres) sum += d;
  auto quantile = [&](double q) {
    return metres[static_cast<size_t>(q * static_cast<double>(metres.size() - 1) + 0.5)];
  };
  s.mean = 1e3 * sum / static_cast<double>(metres.size());
  s.median = 1e3 * quantile(0.5);
  s.p95 = 1e3 * quantile(0.95);
  s.max = 1e3 * metres.back();
  return s;
}

FitMetrics fit_metrics(const model::BodyModel& model, const model::Params& params, const model::PointCloud& scan,
                       const Landmarks& landmarks, model::PoseCorrectives correctives, int threads) {
  model::EvaluateOptions options;
  options.correctives = correctives;
  const Eigen::MatrixX3d vertices = model::evaluate(model, params, options).vertices;
  FitMetrics metrics = surface_metrics(vertices, model.faces, scan, threads);
  for (const auto& [name, point] : landmarks)
    metrics.landmark_distance_mm[name] = 1e3 * (vertices.row(model.landmark_vertex(name)).transpose() - point).norm();
  return metrics;
}

FitMetrics surface_metrics(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                           const model::PointCloud& scan, int threads) {
  FitMetrics metrics;
  if (scan.empty()) return metrics;
  std::vector<double> distances;
  for (const SurfacePoint& p : closest_surface_points(vertices, faces, scan.points, {}, threads))
    distances.push_back(p.distance);
  metrics.scan_to_mesh = distance_stats_mm(std::move(distances));
  std::vector<int> rows;
  ScanIndex(scan.points, Eigen::MatrixX3d()).nearest(vertices, rows, distances);
  metrics.mesh_to_scan = distance_stats_mm(std::move(distances));
  return metrics;
}

}  // namespace varen::registration

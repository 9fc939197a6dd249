#include "support/surface_distance.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "varen/registration/correspondences.h"

namespace varen::testing {

SurfaceDistance points_to_surface(const Eigen::MatrixX3d& points, const model::TriangleMesh& surface) {
  const std::vector<registration::SurfacePoint> closest =
      registration::closest_surface_points(surface.vertices, surface.faces, points);
  std::vector<double> mm;
  mm.reserve(closest.size());
  for (const registration::SurfacePoint& point : closest) mm.push_back(1000.0 * point.distance);
  SurfaceDistance result;
  result.points = static_cast<long long>(mm.size());
  if (mm.empty()) return result;
  double sum = 0.0;
  for (double d : mm) sum += d;
  result.mean_mm = sum / static_cast<double>(mm.size());
  std::sort(mm.begin(), mm.end());
  result.p95_mm = mm[static_cast<size_t>(std::floor(0.95 * static_cast<double>(mm.size() - 1)))];
  result.max_mm = mm.back();
  return result;
}

Eigen::MatrixX3d sample_surface(const model::TriangleMesh& mesh, int count) {
  const Eigen::Index faces = mesh.faces.rows();
  std::vector<double> cumulative(static_cast<size_t>(faces));
  double total = 0.0;
  for (Eigen::Index f = 0; f < faces; ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                          c = mesh.vertices.row(mesh.faces(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[static_cast<size_t>(f)] = total;
  }
  Eigen::MatrixX3d samples(count, 3);
  for (int i = 0; i < count; ++i) {
    // Evenly spaced in cumulative area, with a low-discrepancy point inside the face.
    const double target = (static_cast<double>(i) + 0.5) / count * total;
    const auto face = static_cast<Eigen::Index>(std::lower_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin());
    double u = std::fmod(0.5 + i * 0.6180339887498949, 1.0), v = std::fmod(0.5 + i * 0.7548776662466927, 1.0);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const Eigen::Index f = std::min(face, faces - 1);
    samples.row(i) = (1.0 - u - v) * mesh.vertices.row(mesh.faces(f, 0)) + u * mesh.vertices.row(mesh.faces(f, 1)) +
                     v * mesh.vertices.row(mesh.faces(f, 2));
  }
  return samples;
}

TwoWayDistance two_way_surface_distance(const model::TriangleMesh& registration, const model::TriangleMesh& truth,
                                        int samples) {
  TwoWayDistance result;
  result.registration_to_truth = points_to_surface(registration.vertices, truth);
  const int count = samples > 0 ? samples : static_cast<int>(truth.vertices.rows());
  result.truth_to_registration = points_to_surface(sample_surface(truth, count), registration);
  return result;
}

}  // namespace varen::testing

#include "varen/tools/evaluation/correspondence_drift.h"

#include <string>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

void check_vertices(const std::vector<int>& vertices, Eigen::Index rows, const char* what) {
  for (int v : vertices) {
    if (v < 0 || v >= rows)
      throw Error(std::string(what) + ": registered vertex " + std::to_string(v) + " is outside the mesh's " +
                  std::to_string(rows) + " vertices");
  }
}

}  // namespace

SurfaceAnchors locate_on_surface(const Eigen::MatrixX3d& registered, const std::vector<int>& vertices,
                                 const Eigen::MatrixX3d& true_vertices, const Eigen::MatrixX3i& true_faces) {
  if (true_faces.rows() == 0) throw Error("locate_on_surface: the true mesh has no faces");
  check_vertices(vertices, registered.rows(), "locate_on_surface");
  SurfaceAnchors anchors;
  anchors.vertices = vertices;
  anchors.true_vertex_count = static_cast<int>(true_vertices.rows());
  anchors.points = registration::closest_surface_points(true_vertices, true_faces, registered, vertices);
  return anchors;
}

registration::DistanceStats correspondence_drift(const SurfaceAnchors& anchors, const Eigen::MatrixX3d& true_vertices,
                                                 const Eigen::MatrixX3d& registered) {
  if (true_vertices.rows() != anchors.true_vertex_count)
    throw Error("correspondence_drift: the true mesh has " + std::to_string(true_vertices.rows()) +
                " vertices, the reference frame's had " + std::to_string(anchors.true_vertex_count) +
                " (the true topology must stay fixed along a sequence)");
  check_vertices(anchors.vertices, registered.rows(), "correspondence_drift");
  std::vector<double> drift;
  drift.reserve(anchors.points.size());
  for (size_t i = 0; i < anchors.points.size(); ++i) {
    const registration::SurfacePoint& p = anchors.points[i];
    Eigen::Vector3d anchored = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) anchored += p.barycentric[k] * true_vertices.row(p.corners[k]).transpose();
    drift.push_back((anchored - registered.row(anchors.vertices[i]).transpose()).norm());
  }
  return registration::distance_stats_mm(std::move(drift));
}

}  // namespace varen::tools

#include "varen/tools/simulator/horse_anchors.h"

#include <Eigen/Geometry>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

std::vector<int> named_vertices(const std::map<std::string, std::vector<int>>* parts,
                                const std::vector<std::string>& names, int vertex_count) {
  std::vector<int> vertices;
  if (parts == nullptr) return vertices;
  for (const std::string& name : names) {
    const auto it = parts->find(name);
    if (it == parts->end()) return {};
    for (int v : it->second) {
      if (v < 0 || v >= vertex_count) {
        throw Error("horse anchors: part '" + name + "' has vertex " + std::to_string(v) + ", outside the mesh's " +
                    std::to_string(vertex_count) + " vertices");
      }
      vertices.push_back(v);
    }
  }
  return vertices;
}

Eigen::Vector3d centroid(const Eigen::MatrixX3d& points, const std::vector<int>& ids) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v : ids) sum += points.row(v).transpose();
  return sum / static_cast<double>(ids.size());
}

Eigen::Vector3d horizontal(const Eigen::Vector3d& v, const Eigen::Vector3d& up) { return v - v.dot(up) * up; }

}  // namespace

HorseAnchors find_horse_anchors(const model::TriangleMesh& horse, const Eigen::Vector3d& up,
                                const std::map<std::string, std::vector<int>>* parts, const HorseAnchorParts& names) {
  const Eigen::MatrixX3d& v = horse.vertices;
  if (v.rows() == 0) throw Error("horse anchors: the horse mesh has no vertices");
  const int count = static_cast<int>(v.rows());
  HorseAnchors anchors;
  anchors.head = named_vertices(parts, names.head, count);
  anchors.left_shoulder = named_vertices(parts, names.left_shoulder, count);
  anchors.right_shoulder = named_vertices(parts, names.right_shoulder, count);
  const double front = v.col(0).maxCoeff();
  const double length = front - v.col(0).minCoeff();
  if (anchors.head.empty()) {
    for (int i = 0; i < count; ++i) {
      if (v(i, 0) >= front - 0.15 * length) anchors.head.push_back(i);
    }
  }
  if (anchors.left_shoulder.empty() || anchors.right_shoulder.empty()) {
    anchors.left_shoulder.clear();
    anchors.right_shoulder.clear();
    for (int i = 0; i < count; ++i) {
      if (v(i, 0) <= front - 0.30 * length && v(i, 0) >= front - 0.45 * length) {
        (v(i, 2) < 0 ? anchors.left_shoulder : anchors.right_shoulder).push_back(i);
      }
    }
    if (anchors.left_shoulder.empty()) anchors.left_shoulder = anchors.head;
    if (anchors.right_shoulder.empty()) anchors.right_shoulder = anchors.head;
  }
  const Eigen::Vector3d body = v.colwise().mean().transpose();
  Eigen::Vector3d forward = horizontal(centroid(v, anchors.head) - body, up);
  if (forward.norm() < 1e-6) forward = horizontal(Eigen::Vector3d::UnitX(), up);
  anchors.forward = forward.normalized();
  anchors.right = anchors.forward.cross(up).normalized();
  return anchors;
}

Eigen::MatrixX3d vertex_normals(const model::TriangleMesh& mesh) {
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(mesh.vertices.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a).transpose();  // Twice the area, as a weight.
    for (int k = 0; k < 3; ++k) normals.row(mesh.faces(f, k)) += area_normal;
  }
  for (Eigen::Index i = 0; i < normals.rows(); ++i) {
    const double norm = normals.row(i).norm();
    if (norm > 0) normals.row(i) /= norm;
  }
  return normals;
}

}  // namespace varen::tools

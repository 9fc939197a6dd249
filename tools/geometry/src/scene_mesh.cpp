#include "varen/tools/geometry/scene_mesh.h"

#include "varen/model/error.h"

namespace varen::tools {

const char* point_label_name(PointLabel label) {
  switch (label) {
    case PointLabel::Horse:
      return "horse";
    case PointLabel::Floor:
      return "floor";
    case PointLabel::Handler:
      return "handler";
    case PointLabel::Rope:
      return "rope";
    case PointLabel::Outlier:
      return "outlier";
  }
  return "unknown";
}

void append_to_scene(SceneMesh& scene, const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                     PointLabel label) {
  if (faces.size() > 0 && (faces.minCoeff() < 0 || faces.maxCoeff() >= vertices.rows())) {
    throw Error(std::string("scene mesh '") + point_label_name(label) + "': a face index is outside [0, " +
                std::to_string(vertices.rows()) + ")");
  }
  const Eigen::Index v0 = scene.vertices.rows();
  const Eigen::Index f0 = scene.faces.rows();
  scene.vertices.conservativeResize(v0 + vertices.rows(), 3);
  scene.vertices.bottomRows(vertices.rows()) = vertices;
  scene.faces.conservativeResize(f0 + faces.rows(), 3);
  scene.faces.bottomRows(faces.rows()) = faces.array() + static_cast<int>(v0);
  scene.labels.conservativeResize(f0 + faces.rows());
  scene.labels.tail(faces.rows()).setConstant(static_cast<std::uint8_t>(label));
  scene.source_faces.conservativeResize(f0 + faces.rows());
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    scene.source_faces[f0 + f] = label == PointLabel::Horse ? static_cast<int>(f) : -1;
  }
}

}  // namespace varen::tools

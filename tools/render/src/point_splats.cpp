#include "varen/tools/render/point_splats.h"

#include "varen/model/error.h"

namespace varen::tools {

RenderMesh point_splats(const Eigen::MatrixX3d& points, double radius, const Eigen::Vector3d& color) {
  if (!(radius > 0.0)) throw Error("point_splats: the radius must be positive, got " + std::to_string(radius));
  static const int corner_faces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                         {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const Eigen::Index n = points.rows();
  RenderMesh mesh;
  mesh.vertices.resize(6 * n, 3);
  mesh.faces.resize(8 * n, 3);
  mesh.color = color;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::RowVector3d offset = Eigen::RowVector3d::Zero();
      offset(axis) = radius;
      mesh.vertices.row(6 * i + 2 * axis) = points.row(i) + offset;
      mesh.vertices.row(6 * i + 2 * axis + 1) = points.row(i) - offset;
    }
    for (int f = 0; f < 8; ++f) {
      for (int c = 0; c < 3; ++c) mesh.faces(8 * i + f, c) = static_cast<int>(6 * i) + corner_faces[f][c];
    }
  }
  return mesh;
}

}  // namespace varen::tools

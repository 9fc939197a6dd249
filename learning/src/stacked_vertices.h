#pragma once
// V x 3 vertices as the vertex-major 3V vector every learner solves for (row 3v + c is
// coordinate c of vertex v, as in body_model.h).

#include <Eigen/Core>

namespace varen::learning::detail {

inline Eigen::VectorXd stacked_vertices(const Eigen::MatrixX3d& vertices) {
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> rows = vertices;
  return Eigen::Map<const Eigen::VectorXd>(rows.data(), rows.size());
}

}  // namespace varen::learning::detail

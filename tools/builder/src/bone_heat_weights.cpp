#include "varen/tools/builder/bone_heat_weights.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "varen/model/error.h"
#include "varen/model/spatial/triangle_tree.h"

namespace varen::tools {
namespace {

Eigen::Vector3d closest_on_segment(const BoneSegment& bone, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = bone.to - bone.from;
  const double t = std::clamp((p - bone.from).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return bone.from + t * d;
}

// Cotangent Laplacian (positive semi-definite; negative cotangent sums clamped to zero so the
// operator stays an M-matrix and the heat weights non-negative) plus the lumped vertex areas.
void cotangent_laplacian(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, Eigen::SparseMatrix<double>& L,
                         Eigen::VectorXd& area) {
  std::vector<Eigen::Triplet<double>> off_diagonal;
  area = Eigen::VectorXd::Zero(V.rows());
  Eigen::SparseMatrix<double> W(V.rows(), V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k), j = F(f, (k + 1) % 3), o = F(f, (k + 2) % 3);
      const Eigen::Vector3d a = V.row(i) - V.row(o), b = V.row(j) - V.row(o);
      const double cot = a.dot(b) / std::max(a.cross(b).norm(), 1e-20);
      off_diagonal.emplace_back(i, j, 0.5 * cot);
      off_diagonal.emplace_back(j, i, 0.5 * cot);
    }
    const Eigen::Vector3d e1 = V.row(F(f, 1)) - V.row(F(f, 0)), e2 = V.row(F(f, 2)) - V.row(F(f, 0));
    const double face_area = 0.5 * e1.cross(e2).norm();
    for (int k = 0; k < 3; ++k) area[F(f, k)] += face_area / 3.0;
  }
  W.setFromTriplets(off_diagonal.begin(), off_diagonal.end());
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(V.rows());
  for (int k = 0; k < W.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
      const double w = std::max(it.value(), 0.0);
      if (it.row() == it.col() || w == 0.0) continue;
      entries.emplace_back(it.row(), it.col(), -w);
      diagonal[it.row()] += w;
    }
  for (Eigen::Index i = 0; i < V.rows(); ++i) entries.emplace_back(i, i, diagonal[i]);
  L.resize(V.rows(), V.rows());
  L.setFromTriplets(entries.begin(), entries.end());
}

}  // namespace

model::SparseRowMatrix bone_heat_weights(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                         const std::vector<BoneSegment>& bones, const BoneHeatOptions& options) {
  const Eigen::Index V = vertices.rows();
  const int J = static_cast<int>(bones.size());
  if (J == 0 || V == 0 || faces.rows() == 0) throw Error("bone heat: needs vertices, faces and at least one bone");

  const model::TriangleTree tree(vertices, faces);

  // Nearest visible bone of each vertex: among the bones that reach it (all of them when none
  // does), in order of distance, the first whose connecting segment (started 1 mm off the skin)
  // does not cross the surface; the nearest one if none is visible.
  std::vector<int> nearest(V);
  Eigen::VectorXd heat(V);
  std::vector<int> order;
  std::vector<double> distance(J);
  for (Eigen::Index i = 0; i < V; ++i) {
    const Eigen::Vector3d p = vertices.row(i);
    order.clear();
    for (int j = 0; j < J; ++j) {
      distance[j] = (closest_on_segment(bones[j], p) - p).norm();
      if (distance[j] <= bones[j].reach) order.push_back(j);
    }
    if (order.empty()) {
      order.resize(J);
      std::iota(order.begin(), order.end(), 0);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return distance[a] < distance[b]; });
    nearest[i] = order[0];
    for (int j : order) {
      const Eigen::Vector3d q = closest_on_segment(bones[j], p);
      const double d = distance[j];
      if (d < 2e-3) {
        nearest[i] = j;
        break;
      }
      const Eigen::Vector3d start = p + (q - p) * (1e-3 / d);
      if (!tree.segment_hits(start, q)) {
        nearest[i] = j;
        break;
      }
    }
    const double d = std::max(distance[nearest[i]], 1e-3);
    heat[i] = options.heat_constant / (d * d);
  }

  Eigen::SparseMatrix<double> L;
  Eigen::VectorXd area;
  cotangent_laplacian(vertices, faces, L, area);
  Eigen::SparseMatrix<double> system = L;
  for (Eigen::Index i = 0; i < V; ++i) system.coeffRef(i, i) += area[i] * heat[i];
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
  if (solver.info() != Eigen::Success) throw Error("bone heat: the diffusion system could not be factorised");

  Eigen::MatrixXd weights(V, J);
  for (int j = 0; j < J; ++j) {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(V);
    for (Eigen::Index i = 0; i < V; ++i)
      if (nearest[i] == j) rhs[i] = area[i] * heat[i];
    weights.col(j) = solver.solve(rhs);
  }

  // A bone's weights fade out between its reach and twice it: diffusion alone would carry a short
  // bone's weight along the skin to vertices that other bones took.
  for (int j = 0; j < J; ++j) {
    if (!std::isfinite(bones[j].reach)) continue;
    for (Eigen::Index i = 0; i < V; ++i) {
      const Eigen::Vector3d p = vertices.row(i);
      const double excess = (closest_on_segment(bones[j], p) - p).norm() / bones[j].reach - 1.0;
      if (excess > 0.0) weights(i, j) *= std::max(0.0, 1.0 - excess);
    }
  }

  std::vector<Eigen::Triplet<double>> entries;
  std::vector<int> columns(J);
  for (Eigen::Index i = 0; i < V; ++i) {
    std::iota(columns.begin(), columns.end(), 0);
    std::stable_sort(columns.begin(), columns.end(), [&](int a, int b) { return weights(i, a) > weights(i, b); });
    const int keep = std::min(options.max_influences, J);
    double total = 0.0;
    for (int k = 0; k < keep; ++k) total += std::max(weights(i, columns[k]), 0.0);
    if (total <= 0.0) {
      entries.emplace_back(i, nearest[i], 1.0);
      continue;
    }
    for (int k = 0; k < keep; ++k) {
      const double w = std::max(weights(i, columns[k]), 0.0) / total;
      if (w > 0.0) entries.emplace_back(i, columns[k], w);
    }
  }
  model::SparseRowMatrix result(V, J);
  result.setFromTriplets(entries.begin(), entries.end());
  return result;
}

}  // namespace varen::tools

#pragma once
// The global step of the refinement: the sparse normal equations over the free vertices,
//   (w_arap L + sum_t s_t b_t b_t^T + diag(c)) X = w_arap B(R) + sum_t s_t b_t target_t^T + diag(c) M
// with the fixed vertices' known positions moved to the right-hand side. The matrix pattern is the
// mesh adjacency (data terms live on faces, so they never add entries): it is analysed once and
// refactored numerically whenever the terms change; each ARAP step then costs one solve.

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

namespace varen::registration::detail {

// One quadratic term s |sum_k b_k x_{c_k} - target|^2 (a vertex term has b = (1, 0, 0)).
struct PointTerm {
  Eigen::Vector3i corners = Eigen::Vector3i::Zero();
  Eigen::Vector3d barycentric = Eigen::Vector3d(1, 0, 0);
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double weight = 0.0;
};

class RefineSystem {
 public:
  // `laplacian` V x V (arap.h), `fixed` vertex ids held at their rows of `anchor` (V x 3).
  RefineSystem(const Eigen::SparseMatrix<double>& laplacian, double arap_weight, const std::vector<int>& fixed,
               const Eigen::MatrixX3d& anchor);

  // Assembles and factorises the matrix for `terms` and per-vertex coupling weights `coupling` (V)
  // towards `anchor`. Throws varen::Error when the matrix is not positive definite.
  void factorize(const std::vector<PointTerm>& terms, const Eigen::VectorXd& coupling);

  // All V vertices: the free ones solved with ARAP right-hand side `arap_rhs` (V x 3), the fixed
  // ones at their anchors.
  Eigen::MatrixX3d solve(const Eigen::MatrixX3d& arap_rhs) const;

 private:
  double arap_weight_;
  Eigen::MatrixX3d anchor_;
  std::vector<int> free_index_;         // V: row in the system, -1 for fixed vertices.
  std::vector<int> free_vertices_;      // Row -> vertex.
  Eigen::SparseMatrix<double> base_;    // w_arap L over the free vertices (full symmetric storage).
  Eigen::SparseMatrix<double> matrix_;  // base_ plus the current terms.
  Eigen::MatrixX3d fixed_rhs_;          // ARAP coupling of free rows to fixed neighbours.
  Eigen::MatrixX3d term_rhs_;           // The current terms' right-hand side.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  bool analysed_ = false;
};

}  // namespace varen::registration::detail

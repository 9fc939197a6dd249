#include "refine_system.h"

#include "varen/model/error.h"

namespace varen::registration::detail {

RefineSystem::RefineSystem(const Eigen::SparseMatrix<double>& laplacian, double arap_weight,
                           const std::vector<int>& fixed, const Eigen::MatrixX3d& anchor)
    : arap_weight_(arap_weight), anchor_(anchor), free_index_(static_cast<size_t>(anchor.rows()), 0) {
  for (int v : fixed) free_index_[static_cast<size_t>(v)] = -1;
  for (size_t v = 0; v < free_index_.size(); ++v) {
    if (free_index_[v] < 0) continue;
    free_index_[v] = static_cast<int>(free_vertices_.size());
    free_vertices_.push_back(static_cast<int>(v));
  }
  const Eigen::Index n = static_cast<Eigen::Index>(free_vertices_.size());
  fixed_rhs_ = Eigen::MatrixX3d::Zero(n, 3);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<size_t>(laplacian.nonZeros()));
  for (Eigen::Index c = 0; c < laplacian.outerSize(); ++c) {
    const int fc = free_index_[static_cast<size_t>(c)];
    for (Eigen::SparseMatrix<double>::InnerIterator it(laplacian, c); it; ++it) {
      const int fr = free_index_[static_cast<size_t>(it.row())];
      if (fr < 0) continue;
      if (fc >= 0) {
        entries.emplace_back(fr, fc, arap_weight * it.value());
      } else {
        fixed_rhs_.row(fr) -= arap_weight * it.value() * anchor.row(c);
      }
    }
  }
  base_.resize(n, n);
  base_.setFromTriplets(entries.begin(), entries.end());
  base_.makeCompressed();
}

void RefineSystem::factorize(const std::vector<PointTerm>& terms, const Eigen::VectorXd& coupling) {
  matrix_ = base_;
  term_rhs_ = Eigen::MatrixX3d::Zero(base_.rows(), 3);
  for (const PointTerm& term : terms) {
    for (int a = 0; a < 3; ++a) {
      const int row = free_index_[static_cast<size_t>(term.corners[a])];
      if (row < 0 || term.barycentric[a] == 0.0) continue;
      const double weight_a = term.weight * term.barycentric[a];
      term_rhs_.row(row) += weight_a * term.target.transpose();
      for (int b = 0; b < 3; ++b) {
        if (term.barycentric[b] == 0.0) continue;
        const int vertex_b = term.corners[b];
        const int col = free_index_[static_cast<size_t>(vertex_b)];
        const double value = weight_a * term.barycentric[b];
        if (col >= 0) {
          matrix_.coeffRef(row, col) += value;
        } else {
          term_rhs_.row(row) -= value * anchor_.row(vertex_b);
        }
      }
    }
  }
  for (Eigen::Index r = 0; r < matrix_.rows(); ++r) {
    const int v = free_vertices_[static_cast<size_t>(r)];
    matrix_.coeffRef(r, r) += coupling[v];
    term_rhs_.row(r) += coupling[v] * anchor_.row(v);
  }
  if (!analysed_) {
    solver_.analyzePattern(matrix_);
    analysed_ = true;
  }
  solver_.factorize(matrix_);
  if (solver_.info() != Eigen::Success)
    throw Error("refinement: the linear system is not positive definite (a coupling weight must be > 0)");
}

Eigen::MatrixX3d RefineSystem::solve(const Eigen::MatrixX3d& arap_rhs) const {
  Eigen::MatrixX3d rhs = fixed_rhs_ + term_rhs_;
  for (Eigen::Index r = 0; r < rhs.rows(); ++r)
    rhs.row(r) += arap_weight_ * arap_rhs.row(free_vertices_[static_cast<size_t>(r)]);
  const Eigen::MatrixX3d solved = solver_.solve(rhs);
  Eigen::MatrixX3d vertices = anchor_;
  for (Eigen::Index r = 0; r < solved.rows(); ++r) vertices.row(free_vertices_[static_cast<size_t>(r)]) = solved.row(r);
  return vertices;
}

}  // namespace varen::registration::detail

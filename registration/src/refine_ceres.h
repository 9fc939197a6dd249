#pragma once
// The refinement's energy for fixed correspondences solved by Ceres instead of local/global
// steps: one 3-vector block per vertex position and one angle-axis block per vertex rotation,
// sparse normal Cholesky. Kept so that the two solvers can be compared on the same frames
// (RefineOptions::solver, docs/BENCHMARKS.md "Refinement").

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "refine_system.h"

namespace varen::registration::detail {

// Minimises w_arap E_arap(X, R; rest) + sum_t s_t |b_t . X - target_t|^2 + sum_v c_v |x_v - rest_v|^2
// over the free vertices and all rotations, from `current` with rotations `start_rotations`.
// `weights` are arap.h's cotangent weights, `fixed` vertices keep their rows of `current`.
Eigen::MatrixX3d solve_with_ceres(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                                  const Eigen::MatrixX3d& current, const std::vector<Eigen::Matrix3d>& start_rotations,
                                  const std::vector<PointTerm>& terms, const Eigen::VectorXd& coupling,
                                  const std::vector<int>& fixed, double arap_weight, int max_iterations, int threads);

}  // namespace varen::registration::detail

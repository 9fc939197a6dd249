#include "refine_ceres.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>

#include <cmath>

namespace varen::registration::detail {
namespace {

// sqrt(weight) * ((x_i - x_j) - R(theta_i) e), e the rest edge.
struct ArapEdgeResidual {
  Eigen::Vector3d edge;
  double scale;
  template <class T>
  bool operator()(const T* theta, const T* xi, const T* xj, T* r) const {
    const T e[3] = {T(edge[0]), T(edge[1]), T(edge[2])};
    T rotated[3];
    ceres::AngleAxisRotatePoint(theta, e, rotated);
    for (int c = 0; c < 3; ++c) r[c] = T(scale) * ((xi[c] - xj[c]) - rotated[c]);
    return true;
  }
};

// sqrt(weight) * (sum_k b_k x_k - target) over three distinct corners.
struct FaceResidual {
  Eigen::Vector3d barycentric, target;
  double scale;
  template <class T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    for (int k = 0; k < 3; ++k)
      r[k] = T(scale) * (T(barycentric[0]) * a[k] + T(barycentric[1]) * b[k] + T(barycentric[2]) * c[k] - T(target[k]));
    return true;
  }
};

// sqrt(weight) * (x - target).
struct VertexResidual {
  Eigen::Vector3d target;
  double scale;
  template <class T>
  bool operator()(const T* x, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = T(scale) * (x[k] - T(target[k]));
    return true;
  }
};

}  // namespace

Eigen::MatrixX3d solve_with_ceres(const Eigen::SparseMatrix<double>& weights, const Eigen::MatrixX3d& rest,
                                  const Eigen::MatrixX3d& current, const std::vector<Eigen::Matrix3d>& start_rotations,
                                  const std::vector<PointTerm>& terms, const Eigen::VectorXd& coupling,
                                  const std::vector<int>& fixed, double arap_weight, int max_iterations, int threads) {
  const Eigen::Index V = current.rows();
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> x = current;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> theta(V, 3);
  for (Eigen::Index v = 0; v < V; ++v) {
    Eigen::Vector3d angle_axis;
    ceres::RotationMatrixToAngleAxis(start_rotations[static_cast<size_t>(v)].data(), angle_axis.data());
    theta.row(v) = angle_axis.transpose();
  }
  auto position = [&](int v) { return x.data() + 3 * v; };
  ceres::Problem problem;
  for (Eigen::Index i = 0; i < weights.outerSize(); ++i)
    for (Eigen::SparseMatrix<double>::InnerIterator it(weights, i); it; ++it) {
      if (it.value() <= 0.0) continue;
      const int j = static_cast<int>(it.row());
      auto* cost = new ceres::AutoDiffCostFunction<ArapEdgeResidual, 3, 3, 3, 3>(
          new ArapEdgeResidual{(rest.row(i) - rest.row(j)).transpose(), std::sqrt(0.5 * arap_weight * it.value())});
      problem.AddResidualBlock(cost, nullptr, theta.data() + 3 * i, position(static_cast<int>(i)), position(j));
    }
  for (const PointTerm& term : terms) {
    const double scale = std::sqrt(term.weight);
    const Eigen::Vector3i& c = term.corners;
    if (c[0] == c[1] && c[1] == c[2]) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<VertexResidual, 3, 3>(new VertexResidual{term.target, scale}), nullptr,
          position(c[0]));
    } else {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FaceResidual, 3, 3, 3, 3>(
                                   new FaceResidual{term.barycentric, term.target, scale}),
                               nullptr, position(c[0]), position(c[1]), position(c[2]));
    }
  }
  for (Eigen::Index v = 0; v < V; ++v)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<VertexResidual, 3, 3>(
                                 new VertexResidual{rest.row(v).transpose(), std::sqrt(coupling[v])}),
                             nullptr, position(static_cast<int>(v)));
  for (int v : fixed) problem.SetParameterBlockConstant(position(v));

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = max_iterations;
  options.num_threads = threads;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return x;
}

}  // namespace varen::registration::detail

#include "varen/tools/joint_regressor_fit.h"

#include <ceres/ceres.h>

#include <cmath>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

constexpr double kPositionScale = 1e-4;  // A 0.1 mm joint error costs as much as one unit of spreading.

// Residuals: 3 position, 1 partition of unity, K spreading. Linear in w, so the Jacobian is constant.
class RingCost : public ceres::CostFunction {
 public:
  RingCost(const Eigen::Matrix3Xd& ring, const Eigen::Vector3d& joint, double spreading)
      : ring_(ring), joint_(joint), spreading_(std::sqrt(spreading)) {
    set_num_residuals(4 + static_cast<int>(ring.cols()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(ring.cols()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Index K = ring_.cols();
    const Eigen::Map<const Eigen::VectorXd> w(parameters[0], K);
    Eigen::Map<Eigen::VectorXd> r(residuals, 4 + K);
    r.head<3>() = (ring_ * w - joint_) / kPositionScale;
    r[3] = (w.sum() - 1.0) / kPositionScale;
    r.tail(K) = spreading_ * (w.array() - 1.0 / K).matrix();
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(jacobians[0], 4 + K, K);
      jac.setZero();
      jac.topRows<3>() = ring_ / kPositionScale;
      jac.row(3).setConstant(1.0 / kPositionScale);
      jac.bottomRows(K).diagonal().setConstant(spreading_);
    }
    return true;
  }

 private:
  Eigen::Matrix3Xd ring_;
  Eigen::Vector3d joint_;
  double spreading_;
};

// Non-negative weights over `ring` (3 x K) reproducing `joint`.
Eigen::VectorXd solve_ring(const Eigen::Matrix3Xd& ring, const Eigen::Vector3d& joint, double spreading) {
  const Eigen::Index K = ring.cols();
  Eigen::VectorXd w = Eigen::VectorXd::Constant(K, 1.0 / K);
  ceres::Problem problem;
  problem.AddResidualBlock(new RingCost(ring, joint, spreading), nullptr, w.data());
  for (Eigen::Index k = 0; k < K; ++k) problem.SetParameterLowerBound(w.data(), static_cast<int>(k), 0.0);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-14;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return w;
}

}  // namespace

model::SparseRowMatrix fit_joint_regressor(const Eigen::MatrixX3d& vertices, int total_vertices,
                                           const Eigen::MatrixX3d& joints, const Eigen::MatrixX3d& axes,
                                           const std::vector<std::string>& names,
                                           const JointRegressorOptions& options) {
  const Eigen::Index J = joints.rows();
  std::vector<Eigen::Triplet<double>> entries;
  for (Eigen::Index j = 0; j < J; ++j) {
    const Eigen::Vector3d joint = joints.row(j);
    const Eigen::Vector3d axis = axes.row(j).normalized();
    double half_width = options.slab_half_width, radius = options.max_radius;
    bool done = false;
    double error = 0.0;
    for (int attempt = 0; attempt < 7 && !done; ++attempt, half_width *= 1.5, radius *= 1.5) {
      std::vector<int> ids;
      for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
        const Eigen::Vector3d d = vertices.row(v).transpose() - joint;
        if (std::abs(d.dot(axis)) < half_width && d.norm() < radius) ids.push_back(static_cast<int>(v));
      }
      if (ids.size() < 4) continue;
      Eigen::Matrix3Xd ring(3, ids.size());
      for (size_t k = 0; k < ids.size(); ++k) ring.col(k) = vertices.row(ids[k]).transpose();
      Eigen::VectorXd w = solve_ring(ring, joint, options.spreading);
      // Weights below 1e-6 carry no information: drop them and renormalise.
      w = (w.array() < 1e-6).select(0.0, w);
      w /= w.sum();
      error = (ring * w - joint).norm();
      if (error > options.max_error) continue;
      for (size_t k = 0; k < ids.size(); ++k)
        if (w[k] > 0.0) entries.emplace_back(static_cast<int>(j), ids[k], w[k]);
      done = true;
    }
    if (!done)
      throw Error("joint regressor: joint '" + names[j] + "' cannot be reproduced from the skin around it (error " +
                  std::to_string(error * 1000.0) + " mm); is the joint inside the surface?");
  }
  model::SparseRowMatrix regressor(J, total_vertices);
  regressor.setFromTriplets(entries.begin(), entries.end());
  return regressor;
}

}  // namespace varen::tools

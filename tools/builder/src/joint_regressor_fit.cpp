#include "varen/tools/builder/joint_regressor_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

// The QP  min |w - w0|^2  s.t.  sum_i w_i u_i = 0, sum_i w_i = 1, w >= 0  (u_i = (v_i - joint) / scale)
// has the solution w_i = max(0, w0_i + lambda . u_i + mu). Its four multipliers solve the
// piecewise-linear system F(lambda, mu) = (sum_i w_i u_i, sum_i w_i - 1) = 0, which Ceres solves
// as a 4-parameter least-squares problem with the exact (generalised) Jacobian.
class RingDualResidual : public ceres::SizedCostFunction<4, 4> {
 public:
  RingDualResidual(const Eigen::Matrix3Xd& u, const Eigen::VectorXd& w0) : u_(u), w0_(w0) {}

  static Eigen::VectorXd weights(const Eigen::Matrix3Xd& u, const Eigen::VectorXd& w0, const double* multipliers) {
    const Eigen::Map<const Eigen::Vector3d> lambda(multipliers);
    return (w0 + (u.transpose() * lambda).array().matrix() + Eigen::VectorXd::Constant(w0.size(), multipliers[3]))
        .cwiseMax(0.0);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::VectorXd w = weights(u_, w0_, parameters[0]);
    Eigen::Map<Eigen::Vector4d> r(residuals);
    r.head<3>() = u_ * w;
    r[3] = w.sum() - 1.0;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> jac(jacobians[0]);
      jac.setZero();
      for (Eigen::Index i = 0; i < w.size(); ++i) {
        if (w[i] <= 0.0) continue;
        Eigen::Vector4d a;
        a << u_.col(i), 1.0;
        jac += a * a.transpose();
      }
    }
    return true;
  }

 private:
  const Eigen::Matrix3Xd& u_;
  const Eigen::VectorXd& w0_;
};

// Non-negative weights over `ring` (3 x K) reproducing `joint`, as close as possible to uniform.
Eigen::VectorXd solve_ring(const Eigen::Matrix3Xd& ring, const Eigen::Vector3d& joint) {
  const Eigen::Index K = ring.cols();
  const Eigen::Matrix3Xd offsets = ring.colwise() - joint;
  const double scale = std::max(offsets.colwise().norm().maxCoeff(), 1e-9);
  const Eigen::Matrix3Xd u = offsets / scale;
  const Eigen::VectorXd w0 = Eigen::VectorXd::Constant(K, 1.0 / K);
  double multipliers[4] = {0.0, 0.0, 0.0, 0.0};
  ceres::Problem problem;
  problem.AddResidualBlock(new RingDualResidual(u, w0), nullptr, multipliers);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-20;
  options.gradient_tolerance = 1e-20;
  options.parameter_tolerance = 1e-16;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return RingDualResidual::weights(u, w0, multipliers);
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
      Eigen::VectorXd w = solve_ring(ring, joint);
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

#include "prior_costs.h"

#include <cmath>

#include "varen/model/error.h"

namespace varen::registration {

double smooth_l1_residual(double d, double epsilon) {
  return d / std::sqrt(std::sqrt(d * d + epsilon * epsilon) + epsilon);
}

double smooth_l1_residual_derivative(double d, double epsilon) {
  const double s = std::sqrt(d * d + epsilon * epsilon);
  return (1.0 - d * d / (2.0 * s * (s + epsilon))) / std::sqrt(s + epsilon);
}

ShapePriorCost::ShapePriorCost(int num_betas, double weight) : scale_(std::sqrt(weight)) {
  if (num_betas <= 0) throw Error("ShapePriorCost: the model has no betas");
  if (!(weight >= 0.0)) throw Error("ShapePriorCost: weight must be >= 0");
  mutable_parameter_block_sizes()->push_back(num_betas);
  set_num_residuals(num_betas);
}

bool ShapePriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int n = num_residuals();
  for (int k = 0; k < n; ++k) residuals[k] = scale_ * parameters[0][k];
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::MatrixXd>(jacobians[0], n, n) = scale_ * Eigen::MatrixXd::Identity(n, n);
  }
  return true;
}

PosePriorCost::PosePriorCost(const Eigen::Vector3d& reference, const Eigen::Vector3d& weights, double epsilon)
    : reference_(reference), scale_(weights.cwiseSqrt()), epsilon_(epsilon) {
  if (!(epsilon > 0.0)) throw Error("PosePriorCost: epsilon must be > 0");
  if (!(weights.array() >= 0.0).all()) throw Error("PosePriorCost: weights must be >= 0");
  mutable_parameter_block_sizes()->push_back(3);
  set_num_residuals(3);
}

bool PosePriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  for (int c = 0; c < 3; ++c) {
    const double d = parameters[0][c] - reference_[c];
    residuals[c] = scale_[c] * smooth_l1_residual(d, epsilon_);
    if (jacobians && jacobians[0]) {
      for (int k = 0; k < 3; ++k) jacobians[0][3 * c + k] = 0.0;
      jacobians[0][3 * c + c] = scale_[c] * smooth_l1_residual_derivative(d, epsilon_);
    }
  }
  return true;
}

}  // namespace varen::registration

#pragma once
// Prior terms of a fit (paper section 3.1): a squared shape prior on the betas and a smooth L1
// pose prior on the axis-angle components of one joint.
//
// Ceres minimises squared residuals, so the smooth L1 penalty
//   rho(d) = sqrt(d^2 + eps^2) - eps            (d = x - reference, radians; eps > 0)
// is written as the residual r(d) = d / sqrt(sqrt(d^2 + eps^2) + eps), whose square is exactly
// rho(d) and which is smooth (odd, with slope 1 / sqrt(2 eps) at d = 0). rho is quadratic for
// |d| << eps and grows like |d| for |d| >> eps, so few joints move far instead of all a little.

#include <ceres/cost_function.h>

#include <Eigen/Core>

namespace varen::registration {

// r = sqrt(weight) * betas (B residuals on the betas block). Throws varen::Error when B == 0.
class ShapePriorCost : public ceres::CostFunction {
 public:
  ShapePriorCost(int num_betas, double weight);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double scale_;
};

// r_c = sqrt(weight) * r(x_c - reference_c), c = 0..2, on one joint's 3-vector block.
class PosePriorCost : public ceres::CostFunction {
 public:
  // `epsilon` (radians) is where the penalty turns from quadratic to linear; must be > 0.
  PosePriorCost(const Eigen::Vector3d& reference, double weight, double epsilon);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d reference_;
  double scale_;
  double epsilon_;
};

// The smooth L1 residual r(d) above and its derivative dr/dd.
double smooth_l1_residual(double d, double epsilon);
double smooth_l1_residual_derivative(double d, double epsilon);

}  // namespace varen::registration

#pragma once
// The prior terms of a fit as Ceres cost functions; their penalties are described in
// varen/registration/priors.h.

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include "varen/registration/priors.h"

namespace varen::registration {

// r = sqrt(weight) * betas (B residuals on the betas block). Throws varen::Error when B == 0.
class ShapePriorCost : public ceres::CostFunction {
 public:
  ShapePriorCost(int num_betas, double weight);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double scale_;
};

// r_c = sqrt(weight_c) * r(x_c - reference_c), c = 0..2, on one joint's 3-vector block.
class PosePriorCost : public ceres::CostFunction {
 public:
  // `epsilon` (radians) is where the penalty turns from quadratic to linear; must be > 0.
  PosePriorCost(const Eigen::Vector3d& reference, const Eigen::Vector3d& weights, double epsilon);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d reference_;
  Eigen::Vector3d scale_;
  double epsilon_;
};

}  // namespace varen::registration

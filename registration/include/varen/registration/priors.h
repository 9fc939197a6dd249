#pragma once
// Prior terms of a fit (paper section 3.1): a squared shape prior on the betas and a smooth L1
// pose prior on the axis-angle components of one joint.
//
// Ceres minimises squared residuals, so the smooth L1 penalty
//   rho(d) = sqrt(d^2 + eps^2) - eps            (d = x - reference, radians; eps > 0)
// is written as the residual r(d) = d / sqrt(sqrt(d^2 + eps^2) + eps), whose square is exactly
// rho(d) and which is smooth (odd, with slope 1 / sqrt(2 eps) at d = 0). rho is quadratic for
// |d| << eps and grows like |d| for |d| >> eps, so few joints move far instead of all a little.
// The Ceres costs of both priors are registration/src/prior_costs.h.

namespace varen::registration {

// The smooth L1 residual r(d) above and its derivative dr/dd.
double smooth_l1_residual(double d, double epsilon);
double smooth_l1_residual_derivative(double d, double epsilon);

}  // namespace varen::registration

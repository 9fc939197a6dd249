#include "varen/model/rotation.h"

#include <cmath>

namespace varen::model {
namespace {

// Below this angle the closed-form coefficients lose digits to cancellation; their Taylor series
// (three terms, truncation error ~t^6 < 1e-12) take over.
constexpr double kSeriesAngle = 1e-2;

// R = I + a K + b K^2 with K = [theta]_x; c = (da/dt) / t and d = (db/dt) / t give the derivatives.
struct RodriguesCoefficients {
  double a, b, c, d;
};

RodriguesCoefficients rodrigues_coefficients(double t) {
  const double t2 = t * t;
  if (t < kSeriesAngle) {
    return {1.0 - t2 / 6.0 + t2 * t2 / 120.0, 0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            -1.0 / 3.0 + t2 / 30.0 - t2 * t2 / 840.0, -1.0 / 12.0 + t2 / 180.0 - t2 * t2 / 6720.0};
  }
  const double s = std::sin(t), co = std::cos(t);
  return {s / t, (1.0 - co) / t2, (t * co - s) / (t2 * t), (t * s - 2.0 * (1.0 - co)) / (t2 * t2)};
}

}  // namespace

Eigen::Matrix3d rotation_matrix(const Eigen::Vector3d& theta) {
  const RodriguesCoefficients k = rodrigues_coefficients(theta.norm());
  const Eigen::Matrix3d K = skew(theta);
  return Eigen::Matrix3d::Identity() + k.a * K + k.b * K * K;
}

RotationWithDerivatives rotation_matrix_with_derivatives(const Eigen::Vector3d& theta) {
  const RodriguesCoefficients k = rodrigues_coefficients(theta.norm());
  const Eigen::Matrix3d K = skew(theta);
  const Eigen::Matrix3d K2 = K * K;
  RotationWithDerivatives out;
  out.R = Eigen::Matrix3d::Identity() + k.a * K + k.b * K2;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Matrix3d E = skew(Eigen::Vector3d::Unit(axis));
    out.dR[axis] = k.a * E + k.b * (E * K + K * E) + theta[axis] * (k.c * K + k.d * K2);
  }
  return out;
}

Eigen::Matrix3d rotation_spatial_jacobian(const Eigen::Vector3d& theta) {
  // J_l = I + b K + e K^2 with e = (t - sin t) / t^3 = (1 - a) / t^2.
  const double t = theta.norm();
  const double t2 = t * t;
  const RodriguesCoefficients k = rodrigues_coefficients(t);
  const double e = t < kSeriesAngle ? 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 : (1.0 - k.a) / t2;
  const Eigen::Matrix3d K = skew(theta);
  return Eigen::Matrix3d::Identity() + k.b * K + e * K * K;
}

Eigen::Vector3d axis_angle(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd rotation(R);
  return rotation.angle() * rotation.axis();
}

Eigen::Vector3d axis_angle(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd rotation(q);
  return rotation.angle() * rotation.axis();
}

Eigen::Vector4d quaternion_wxyz(const Eigen::Vector3d& theta) { return quaternion_wxyz_with_derivative(theta).q; }

QuaternionWithDerivative quaternion_wxyz_with_derivative(const Eigen::Vector3d& theta) {
  // q = (cos(t/2), s theta) with s = sin(t/2) / t; ds/dtheta_a = s' theta_a with s' = (ds/dt) / t.
  const double t = theta.norm();
  const double t2 = t * t;
  double s, s_prime;
  if (t < kSeriesAngle) {
    s = 0.5 - t2 / 48.0 + t2 * t2 / 3840.0;
    s_prime = -1.0 / 24.0 + t2 / 960.0 - t2 * t2 / 107520.0;
  } else {
    const double half_sin = std::sin(0.5 * t), half_cos = std::cos(0.5 * t);
    s = half_sin / t;
    s_prime = (0.5 * t * half_cos - half_sin) / (t2 * t);
  }
  QuaternionWithDerivative out;
  out.q << std::cos(0.5 * t), s * theta;
  // dw/dtheta_a = -sin(t/2) / 2 * theta_a / t = -(s / 2) theta_a.
  out.dq.row(0) = -0.5 * s * theta.transpose();
  out.dq.bottomRows<3>() = s * Eigen::Matrix3d::Identity() + s_prime * theta * theta.transpose();
  return out;
}

}  // namespace varen::model

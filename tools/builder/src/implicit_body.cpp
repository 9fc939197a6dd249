#include "varen/tools/builder/implicit_body.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace varen::tools {
namespace {

// Polynomial smooth minimum (blend radius k): equals min(a, b) when |a - b| >= k.
double smooth_min(double a, double b, double k) {
  if (k <= 0.0) return std::min(a, b);
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * h * h * k;
}

double smooth_max(double a, double b, double k) { return -smooth_min(-a, -b, k); }

// Approximate signed distance to an origin-centred ellipsoid with radii r, exact on the surface
// and first-order accurate near it (the usual k0 (k0 - 1) / k1 bound).
double ellipsoid_value(const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
  const double k0 = q.cwiseQuotient(r).norm();
  const double k1 = q.cwiseQuotient(r.cwiseProduct(r)).norm();
  if (k1 < 1e-12) return -r.minCoeff();
  return k0 * (k0 - 1.0) / k1;
}

}  // namespace

ImplicitBody::ImplicitBody(std::vector<SkinPrimitive> primitives, double ground_blend)
    : primitives_(std::move(primitives)), ground_blend_(ground_blend) {
  for (const auto& primitive : primitives_) prepared_.push_back(prepare(primitive));
}

ImplicitBody::Prepared ImplicitBody::prepare(const SkinPrimitive& primitive) {
  Prepared prepared;
  prepared.primitive = primitive;
  if (primitive.is_ellipsoid) {
    return prepared;
  }
  const Eigen::Vector3d d = primitive.to - primitive.from;
  prepared.length = d.norm();
  prepared.axis = d / prepared.length;
  // Lateral is the world z direction made perpendicular to the axis, so that "sagittal" radii
  // stay in the body's plane of symmetry for midline and limb segments alike.
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ() - prepared.axis.z() * prepared.axis;
  if (lateral.norm() < 1e-6) lateral = Eigen::Vector3d::UnitY() - prepared.axis.y() * prepared.axis;
  prepared.lateral = lateral.normalized();
  prepared.sagittal = prepared.lateral.cross(prepared.axis).normalized();
  return prepared;
}

double ImplicitBody::primitive_value(const Prepared& prepared, const Eigen::Vector3d& p) {
  const SkinPrimitive& primitive = prepared.primitive;
  if (primitive.is_ellipsoid) return ellipsoid_value(p - primitive.from, primitive.radii);
  const Eigen::Vector3d rel = p - primitive.from;
  const double along = rel.dot(prepared.axis);
  const double t = std::clamp(along / prepared.length, 0.0, 1.0);
  // Piecewise-linear cross-section radii at t (constant before the first and after the last section).
  const auto& sections = primitive.sections;
  double r_sagittal = sections.front().y(), r_lateral = sections.front().z();
  if (t >= sections.back().x()) {
    r_sagittal = sections.back().y();
    r_lateral = sections.back().z();
  } else {
    for (size_t s = 1; s < sections.size(); ++s) {
      if (t <= sections[s].x()) {
        const double w = (t - sections[s - 1].x()) / (sections[s].x() - sections[s - 1].x());
        if (t >= sections[s - 1].x()) {
          r_sagittal = (1 - w) * sections[s - 1].y() + w * sections[s].y();
          r_lateral = (1 - w) * sections[s - 1].z() + w * sections[s].z();
        }
        break;
      }
    }
  }
  // Beyond either end the cross-section continues as an ellipsoidal cap of the given axial radius.
  const double excess = along < 0.0 ? along : (along > prepared.length ? along - prepared.length : 0.0);
  double r_axial = std::min(r_sagittal, r_lateral);
  if (along < 0.0 && primitive.cap_start > 0.0) r_axial = primitive.cap_start;
  if (along > prepared.length && primitive.cap_end > 0.0) r_axial = primitive.cap_end;
  const Eigen::Vector3d q(excess, rel.dot(prepared.sagittal), rel.dot(prepared.lateral));
  return ellipsoid_value(q, Eigen::Vector3d(r_axial, r_sagittal, r_lateral));
}

double ImplicitBody::value(const Eigen::Vector3d& p) const {
  double f = std::numeric_limits<double>::infinity();
  for (const auto& prepared : prepared_) {
    const SkinPrimitive& primitive = prepared.primitive;
    if (primitive.operation == PrimitiveOperation::kUnion) {
      const double d = primitive_value(prepared, p);
      f = std::isfinite(f) ? smooth_min(f, d, primitive.blend) : d;
    } else {
      f = smooth_max(f, -primitive_value(prepared, p), primitive.blend);
    }
  }
  if (ground_blend_ > 0.0) f = smooth_max(f, -p.y(), ground_blend_);
  return f;
}

Eigen::Vector3d ImplicitBody::gradient(const Eigen::Vector3d& p, double step) const {
  Eigen::Vector3d g;
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d plus = p, minus = p;
    plus[c] += step;
    minus[c] -= step;
    g[c] = (value(plus) - value(minus)) / (2.0 * step);
  }
  return g;
}

Eigen::Vector3d ImplicitBody::project(const Eigen::Vector3d& p, int iterations) const {
  Eigen::Vector3d x = p;
  for (int i = 0; i < iterations; ++i) {
    const double f = value(x);
    const Eigen::Vector3d g = gradient(x);
    const double g2 = g.squaredNorm();
    if (g2 < 1e-12) break;
    x -= (f / g2) * g;
  }
  return x;
}

int ImplicitBody::nearest_primitive(const Eigen::Vector3d& p) const {
  int best = -1;
  double best_value = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < prepared_.size(); ++i) {
    if (prepared_[i].primitive.operation != PrimitiveOperation::kUnion) continue;
    const double d = primitive_value(prepared_[i], p);
    if (d < best_value) {
      best_value = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace varen::tools

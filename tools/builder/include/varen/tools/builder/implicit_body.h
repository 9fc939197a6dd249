#pragma once
// The horse's skin as an implicit surface: a smooth union of the recipe's skin primitives
// (tapered elliptical segments and ellipsoids), minus the subtracted ones (nostrils), clipped
// smoothly by the ground half-space y >= 0 so the soles are flat. value(p) < 0 inside, > 0
// outside, and close to the signed distance (metres) near the surface.

#include <Eigen/Core>
#include <vector>

#include "varen/tools/builder/horse_recipe.h"

namespace varen::tools {

class ImplicitBody {
 public:
  // `ground_blend` is the blend radius (metres) of the ground clip; <= 0 disables the clip.
  ImplicitBody(std::vector<SkinPrimitive> primitives, double ground_blend);

  double value(const Eigen::Vector3d& p) const;
  // Central-difference gradient with step `step` (metres).
  Eigen::Vector3d gradient(const Eigen::Vector3d& p, double step = 1e-5) const;
  // Newton steps along the gradient towards value == 0; returns the projected point.
  Eigen::Vector3d project(const Eigen::Vector3d& p, int iterations) const;
  // Index of the union primitive whose own value at p is smallest (the one p is "made of").
  int nearest_primitive(const Eigen::Vector3d& p) const;

  const std::vector<SkinPrimitive>& primitives() const { return primitives_; }

 private:
  // A primitive with its segment frame precomputed.
  struct Prepared {
    SkinPrimitive primitive;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // Unit segment direction.
    Eigen::Vector3d sagittal =
        Eigen::Vector3d::UnitY();  // Unit, perpendicular to axis, in the plane of axis and z's normal.
    Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ();  // Unit, perpendicular to both.
    double length = 0.0;
  };
  static Prepared prepare(const SkinPrimitive& primitive);
  static double primitive_value(const Prepared& prepared, const Eigen::Vector3d& p);

  std::vector<SkinPrimitive> primitives_;
  std::vector<Prepared> prepared_;
  double ground_blend_;
};

}  // namespace varen::tools

#pragma once
// Fits a sparse, non-negative joint regressor: each joint becomes a convex combination of the
// mesh vertices in a band across its bone (a ring of skin around the joint), so that shape
// changes of the skin move the joint with it. Per joint a small bound-constrained least-squares
// problem is solved with Ceres:
//   min_w  |sum_i w_i v_i - j|^2 / s^2 + (sum_i w_i - 1)^2 / s_1^2 + lambda sum_i (w_i - 1/K)^2,  w >= 0,
// where the last term spreads the weight over the whole ring instead of a few vertices.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::tools {

struct JointRegressorOptions {
  // Initial half width (metres) of the band of vertices across the bone at the joint.
  double slab_half_width = 0.02;
  // Band vertices farther than this from the joint are not used (metres).
  double max_radius = 0.45;
  // Largest accepted distance between the regressed and the wanted joint (metres). When it is not
  // met (the joint is outside the band's convex hull) the band is widened (x1.5, up to 6 times).
  double max_error = 2e-4;
};

// `vertices` V x 3 (only these columns are used; the result has `total_vertices` columns so it can
// address a longer full-resolution vertex array whose prefix these are), `joints` J x 3,
// `axes` J x 3 unit bone directions, `names` J joint names for errors.
// Throws varen::Error naming the joint when no band reproduces it within max_error.
model::SparseRowMatrix fit_joint_regressor(const Eigen::MatrixX3d& vertices, int total_vertices,
                                           const Eigen::MatrixX3d& joints, const Eigen::MatrixX3d& axes,
                                           const std::vector<std::string>& names,
                                           const JointRegressorOptions& options = {});

}  // namespace varen::tools

#pragma once
// A linear shape space learned from prototype shapes in correspondence (paper section 3.1,
// "VAREN Shape Space"): the mean shape, and the principal components of the differences from
// the mean, scaled so that the prototypes' coefficients (betas) have unit variance.
//
// Matrix layout follows body_model.h: vertex-major stacking, row 3*v + c of a direction is
// coordinate c of vertex v, so `directions` drops into BodyModel::shapedirs and
//   shape = mean + reshape(directions * betas)   (betas ~ N(0, 1) over the prototypes).

#include <Eigen/Core>
#include <vector>

namespace varen::model {

struct ShapeSpaceOptions {
  // Number of principal components to keep. 0 keeps every component whose standard deviation is
  // above `relative_tolerance` times the leading one (at most N - 1 for N prototypes). A larger
  // request than that is clipped, never padded with zero directions.
  int num_components = 0;
  // Components with a standard deviation below this fraction of the leading one are treated as
  // numerical noise and dropped. Raise it to ignore tiny variations.
  double relative_tolerance = 1e-9;
};

struct ShapeSpace {
  Eigen::MatrixX3d mean;  // V x 3 mean of the prototypes (their units, metres for horses).
  // (3V) x K principal directions, column k = standard_deviations(k) * unit direction k, in order
  // of decreasing variance. The sign is fixed so that the coordinate of largest magnitude of each
  // unit direction is positive (deterministic; callers may flip a column and its betas).
  Eigen::MatrixXd directions;
  Eigen::VectorXd standard_deviations;       // K sample standard deviations (denominator N - 1).
  Eigen::VectorXd explained_variance_ratio;  // K fractions of the total variance.
  // N x K betas of the prototypes: prototype n = mean + directions * prototype_betas.row(n)^T plus
  // what the dropped components carried.
  Eigen::MatrixXd prototype_betas;
  double total_variance = 0.0;  // Sum of the per-coordinate sample variances.

  int num_components() const { return static_cast<int>(directions.cols()); }
};

// PCA by a thin SVD of the (3V) x N matrix of centred prototypes.
// Throws varen::Error for fewer than two prototypes, prototypes with different vertex counts or
// zero vertices, non-finite coordinates, or a negative num_components.
ShapeSpace build_shape_space(const std::vector<Eigen::MatrixX3d>& prototypes,
                             const ShapeSpaceOptions& options = ShapeSpaceOptions());

}  // namespace varen::model

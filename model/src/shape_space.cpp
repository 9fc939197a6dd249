#include "varen/model/shape_space.h"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "varen/model/error.h"

namespace varen::model {

ShapeSpace build_shape_space(const std::vector<Eigen::MatrixX3d>& prototypes, const ShapeSpaceOptions& options) {
  const int N = static_cast<int>(prototypes.size());
  if (N < 2) throw Error("shape space: need at least 2 prototypes, got " + std::to_string(N));
  if (options.num_components < 0) throw Error("shape space: num_components must be >= 0");
  const Eigen::Index V = prototypes.front().rows();
  if (V == 0) throw Error("shape space: prototype 0 has no vertices");
  for (int n = 0; n < N; ++n) {
    if (prototypes[n].rows() != V) {
      throw Error("shape space: prototype " + std::to_string(n) + " has " + std::to_string(prototypes[n].rows()) +
                  " vertices, expected " + std::to_string(V) +
                  " like prototype 0 (prototypes must be in correspondence)");
    }
    if (!prototypes[n].allFinite())
      throw Error("shape space: prototype " + std::to_string(n) + " has non-finite coordinates");
  }

  ShapeSpace space;
  space.mean = Eigen::MatrixX3d::Zero(V, 3);
  for (const Eigen::MatrixX3d& prototype : prototypes) space.mean += prototype;
  space.mean /= N;

  // Column n: prototype n minus the mean, vertex-major.
  Eigen::MatrixXd centred(3 * V, N);
  for (int n = 0; n < N; ++n) {
    const Eigen::MatrixX3d difference = prototypes[n] - space.mean;
    for (Eigen::Index v = 0; v < V; ++v) centred.block<3, 1>(3 * v, n) = difference.row(v).transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd singular = svd.singularValues();
  const Eigen::VectorXd deviations = singular / std::sqrt(static_cast<double>(N - 1));
  space.total_variance = deviations.squaredNorm();

  int keep = 0;
  while (keep < singular.size() && deviations(keep) > options.relative_tolerance * deviations(0)) ++keep;
  if (options.num_components > 0) keep = std::min(keep, options.num_components);

  space.directions.resize(3 * V, keep);
  space.standard_deviations = deviations.head(keep);
  space.explained_variance_ratio.resize(keep);
  space.prototype_betas.resize(N, keep);
  for (int k = 0; k < keep; ++k) {
    Eigen::VectorXd unit = svd.matrixU().col(k);
    Eigen::VectorXd coefficients = svd.matrixV().col(k) * std::sqrt(static_cast<double>(N - 1));
    Eigen::Index largest = 0;
    unit.cwiseAbs().maxCoeff(&largest);
    if (unit(largest) < 0.0) {
      unit = -unit;
      coefficients = -coefficients;
    }
    space.directions.col(k) = deviations(k) * unit;
    space.prototype_betas.col(k) = coefficients;
    space.explained_variance_ratio(k) = deviations(k) * deviations(k) / space.total_variance;
  }
  return space;
}

}  // namespace varen::model

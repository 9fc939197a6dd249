#include "varen/tools/simulator/offset_field.h"

#include <cmath>
#include <vector>

namespace varen::tools {

Eigen::VectorXd smooth_offset_field(const Eigen::MatrixX3d& rest, const OffsetFieldOptions& options,
                                    SynthRandom& random) {
  Eigen::VectorXd field = Eigen::VectorXd::Zero(rest.rows());
  if (rest.rows() == 0 || options.bumps <= 0) return field;
  const double inverse_variance = 1.0 / (2.0 * options.bump_radius * options.bump_radius);
  for (int k = 0; k < options.bumps; ++k) {
    const Eigen::RowVector3d center = rest.row(static_cast<Eigen::Index>(random.below(rest.rows())));
    const double weight = random.uniform(-1.0, 1.0);
    field += weight * (-(rest.rowwise() - center).rowwise().squaredNorm() * inverse_variance).array().exp().matrix();
  }
  const double peak = field.cwiseAbs().maxCoeff();
  if (peak > 0) field *= options.amplitude / peak;
  return field;
}

}  // namespace varen::tools

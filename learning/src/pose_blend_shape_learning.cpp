#include "varen/learning/pose_blend_shape_learning.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "varen/model/error.h"

namespace varen::learning {

PoseBlendShapeLearningResult learn_pose_blend_shapes(const DeformationStatistics& statistics,
                                                     const PoseBlendShapeLearningOptions& options) {
  if (options.ridge < 0.0) throw Error("pose blend shape learning: ridge must be >= 0");
  if (statistics.target_size() % 3 != 0)
    throw Error("pose blend shape learning: " + std::to_string(statistics.target_size()) +
                " target values is not 3 per vertex");
  const Eigen::MatrixXd gram = statistics.gram();
  const Eigen::MatrixXd cross = statistics.cross();
  Eigen::MatrixXd system = gram;
  system.diagonal().array() += options.ridge;
  PoseBlendShapeLearningResult result;
  result.posedirs = Eigen::LLT<Eigen::MatrixXd>(system).solve(cross.transpose()).transpose();
  const double energy = statistics.target_energy() - 2.0 * result.posedirs.cwiseProduct(cross).sum() +
                        (result.posedirs * gram).cwiseProduct(result.posedirs).sum();
  const double vertices = statistics.target_size() / 3.0;
  result.training_rms_mm = 1e3 * std::sqrt(std::max(energy, 0.0) / vertices);
  result.training_target_rms_mm = 1e3 * std::sqrt(statistics.target_energy() / vertices);
  return result;
}

}  // namespace varen::learning

#include "varen/learning/deformation_statistics.h"

#include <string>

#include "varen/model/error.h"

namespace varen::learning {

DeformationStatistics::DeformationStatistics(int target_size, int num_features)
    : gram_sum_(Eigen::MatrixXd::Zero(num_features, num_features)),
      cross_sum_(Eigen::MatrixXd::Zero(target_size, num_features)) {}

void DeformationStatistics::add(const Eigen::VectorXd& features, const Eigen::VectorXd& target) {
  if (features.size() != gram_sum_.rows() || target.size() != cross_sum_.rows())
    throw Error("deformation statistics: a frame of " + std::to_string(features.size()) + " features and " +
                std::to_string(target.size()) + " target values, expected " + std::to_string(gram_sum_.rows()) +
                " and " + std::to_string(cross_sum_.rows()));
  if (!features.allFinite() || !target.allFinite())
    throw Error("deformation statistics: a frame's features or targets are not finite");
  gram_sum_.selfadjointView<Eigen::Lower>().rankUpdate(features);
  cross_sum_.noalias() += target * features.transpose();
  energy_sum_ += target.squaredNorm();
  ++frames_;
}

Eigen::MatrixXd DeformationStatistics::gram() const {
  if (frames_ == 0) throw Error("deformation statistics: no training frame");
  Eigen::MatrixXd full = gram_sum_.selfadjointView<Eigen::Lower>();
  return full / frames_;
}

Eigen::MatrixXd DeformationStatistics::cross() const {
  if (frames_ == 0) throw Error("deformation statistics: no training frame");
  return cross_sum_ / frames_;
}

double DeformationStatistics::target_energy() const {
  if (frames_ == 0) throw Error("deformation statistics: no training frame");
  return energy_sum_ / frames_;
}

}  // namespace varen::learning

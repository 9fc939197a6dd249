#pragma once
// The sufficient statistics of a linear pose-dependent deformer dv = W f fitted by least squares
// to rest-pose offset targets (training_set.h): with features f_t (P) and targets y_t (3V,
// vertex-major) of N frames,
//   gram  = (1/N) sum_t f_t f_t^T      (P x P)
//   cross = (1/N) sum_t y_t f_t^T      (3V x P)
// so the objective (1/N) sum_t |y_t - W f_t|^2 of any W (or of its rows over any feature subset)
// is known without keeping the frames: frames are added one at a time.

#include <Eigen/Core>

namespace varen::learning {

class DeformationStatistics {
 public:
  // `target_size` = 3V, `num_features` = P.
  DeformationStatistics(int target_size, int num_features);

  // Adds one frame. Throws varen::Error when the sizes differ from the constructor's or a value is
  // not finite.
  void add(const Eigen::VectorXd& features, const Eigen::VectorXd& target);

  int frames() const { return frames_; }
  int num_features() const { return static_cast<int>(gram_sum_.rows()); }
  int target_size() const { return static_cast<int>(cross_sum_.rows()); }
  // The means above; throws varen::Error when no frame was added.
  Eigen::MatrixXd gram() const;
  Eigen::MatrixXd cross() const;
  // (1/N) sum_t |y_t|^2: the objective of W = 0 (no pose-dependent deformation).
  double target_energy() const;

 private:
  Eigen::MatrixXd gram_sum_, cross_sum_;
  double energy_sum_ = 0.0;
  int frames_ = 0;
};

}  // namespace varen::learning

#pragma once
// The data terms of a fit as one Ceres cost function: every residual is a weighted difference
// between a point of the posed model (a barycentric blend of up to three vertices) and a fixed
// target point, optionally projected on a direction (point-to-plane). One Evaluate call poses
// the model once (model::evaluate_with_jacobian on the vertices the targets use) for all
// residuals, which is far cheaper than one model evaluation per residual.
//
// Residual of target t (3 numbers):  r_t = s_t * P_t * (sum_k w_tk * v(corner_tk) - target_t)
// with v the posed vertices (metres) and P_t the identity (point-to-point) or n n^T for a unit
// normal n (point-to-plane). Parameter blocks: ParameterBlocks' order.

#include <ceres/cost_function.h>

#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"

namespace varen::registration {

struct PointTarget {
  Eigen::Vector3i corners = Eigen::Vector3i::Zero();         // Vertex ids (full numbering).
  Eigen::Vector3d barycentric = Eigen::Vector3d(1, 0, 0);    // Weights of the corners.
  Eigen::Vector3d target = Eigen::Vector3d::Zero();          // Metres, model frame after transl.
  Eigen::Matrix3d projection = Eigen::Matrix3d::Identity();  // I, or n n^T for point-to-plane.
  double scale = 1.0;                                        // s_t: sqrt of the term weight.

  static PointTarget vertex(int id, const Eigen::Vector3d& target, double scale);
};

class ModelPointCost : public ceres::CostFunction {
 public:
  // `model` must outlive the cost. `options.vertex_subset` is ignored: the targets decide it.
  ModelPointCost(const model::BodyModel& model, std::vector<PointTarget> targets,
                 const model::EvaluateOptions& options);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  const std::vector<PointTarget>& targets() const { return targets_; }

 private:
  const model::BodyModel& model_;
  std::vector<PointTarget> targets_;
  model::EvaluateOptions options_;
  std::vector<Eigen::Vector3i> local_corners_;  // Corner ids as rows of the evaluated subset.
  mutable model::ModelJacobian jacobian_;       // Reused storage; Ceres evaluates one block at a time.
};

}  // namespace varen::registration

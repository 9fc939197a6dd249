#pragma once
// The model parameters as Ceres parameter blocks: global_orient (3), transl (3), one block per
// body joint 1..J-1 (3, axis-angle relative to the parent) and betas (B; absent when B == 0).
// Per-joint blocks let a stage free or fix joints by name and give each its own prior.

#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"

namespace varen::registration {

class ParameterBlocks {
 public:
  ParameterBlocks(const model::BodyModel& model, const model::Params& params);

  // Block pointers in the order above; stable for the object's lifetime (it is not copyable).
  const std::vector<double*>& blocks() const { return pointers_; }
  std::vector<int> block_sizes() const;
  double* global_orient() { return pointers_[0]; }
  double* transl() { return pointers_[1]; }
  double* joint(int j) { return pointers_[static_cast<size_t>(1 + j)]; }  // j in [1, J).
  double* betas() { return num_betas_ > 0 ? pointers_.back() : nullptr; }
  int num_joints() const { return num_joints_; }
  int num_betas() const { return num_betas_; }

  // The column of the model Jacobian (model::ParameterLayout) where block `block` starts.
  static int layout_column(int block, const model::ParameterLayout& layout);

  // The parameters the blocks hold now.
  model::Params params() const;
  // Params from raw block pointers as Ceres hands them to a cost function (same order).
  static model::Params params_from(double const* const* parameters, int num_joints, int num_betas);

  ParameterBlocks(const ParameterBlocks&) = delete;
  ParameterBlocks& operator=(const ParameterBlocks&) = delete;

 private:
  int num_joints_;
  int num_betas_;
  std::vector<double> storage_;
  std::vector<double*> pointers_;
};

}  // namespace varen::registration

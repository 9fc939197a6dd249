#include "varen/registration/parameter_blocks.h"

#include <algorithm>

namespace varen::registration {

ParameterBlocks::ParameterBlocks(const model::BodyModel& model, const model::Params& params)
    : num_joints_(model.num_joints()), num_betas_(model.num_betas()) {
  storage_.assign(static_cast<size_t>(3 * num_joints_ + 3 + num_betas_), 0.0);
  double* cursor = storage_.data();
  auto take = [&](int size) {
    pointers_.push_back(cursor);
    cursor += size;
  };
  for (int b = 0; b < num_joints_ + 1; ++b) take(3);
  if (num_betas_ > 0) take(num_betas_);
  for (int c = 0; c < 3; ++c) {
    global_orient()[c] = params.global_orient[c];
    transl()[c] = params.transl[c];
  }
  for (int j = 1; j < num_joints_; ++j)
    for (int c = 0; c < 3; ++c) joint(j)[c] = params.body_pose(j - 1, c);
  for (int k = 0; k < std::min<int>(num_betas_, static_cast<int>(params.betas.size())); ++k)
    betas()[k] = params.betas[k];
}

std::vector<int> ParameterBlocks::block_sizes() const {
  std::vector<int> sizes(static_cast<size_t>(num_joints_ + 1), 3);
  if (num_betas_ > 0) sizes.push_back(num_betas_);
  return sizes;
}

int ParameterBlocks::layout_column(int block, const model::ParameterLayout& layout) {
  if (block == 0) return layout.rotation(0);
  if (block == 1) return layout.transl();
  if (block <= layout.num_joints) return layout.rotation(block - 1);
  return layout.betas();
}

model::Params ParameterBlocks::params() const { return params_from(pointers_.data(), num_joints_, num_betas_); }

model::Params ParameterBlocks::params_from(double const* const* parameters, int num_joints, int num_betas) {
  model::Params params;
  params.global_orient = Eigen::Vector3d(parameters[0]);
  params.transl = Eigen::Vector3d(parameters[1]);
  params.body_pose.resize(num_joints - 1, 3);
  for (int j = 1; j < num_joints; ++j) params.body_pose.row(j - 1) = Eigen::RowVector3d(parameters[1 + j]);
  params.betas = num_betas > 0
                     ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(parameters[num_joints + 1], num_betas))
                     : Eigen::VectorXd();
  return params;
}

}  // namespace varen::registration

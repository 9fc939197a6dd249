#include "varen/learning/muscle_drivers.h"

#include <string>

#include "varen/learning/deformation_features.h"
#include "varen/model/error.h"

namespace varen::learning {
namespace {

// D_i's rows times its muscle's weighted block-k features: 3 n_i offsets.
Eigen::VectorXd block_offsets(const model::MuscleDeformer& deformer, int muscle, int block,
                              const Eigen::VectorXd& moved) {
  const Eigen::Vector4d weighted = deformer.A.row(muscle)
                                       .segment<4>(4 * block)
                                       .transpose()
                                       .cwiseProduct(deformer.W_m.row(muscle).segment<4>(4 * block).transpose())
                                       .cwiseProduct(moved.segment<4>(4 * block));
  return deformer.decoders[muscle].middleCols<4>(4 * block) * weighted;
}

// b minus its rest pose: every quaternion's offset from the identity, zeros for the betas.
Eigen::VectorXd moved_features(const Eigen::VectorXd& b, int blocks) {
  Eigen::VectorXd moved = Eigen::VectorXd::Zero(b.size());
  for (int k = 0; k < blocks; ++k) moved.segment<4>(4 * k) = b.segment<4>(4 * k) - Eigen::Vector4d(1, 0, 0, 0);
  return moved;
}

}  // namespace

Eigen::VectorXi muscle_driving_joints(const model::MuscleDeformer& deformer, const Eigen::VectorXd& b) {
  if (b.size() != deformer.num_features() || b.size() < 2 || (b.size() - 2) % 4 != 0)
    throw Error("muscle drivers: " + std::to_string(b.size()) + " features, the muscle deformer has " +
                std::to_string(deformer.num_features()));
  const int blocks = static_cast<int>((b.size() - 2) / 4);
  const Eigen::VectorXd moved = moved_features(b, blocks);
  Eigen::VectorXi drivers = Eigen::VectorXi::Constant(deformer.num_muscles(), -1);
  for (int i = 0; i < deformer.num_muscles(); ++i) {
    double strongest = 0.0;
    for (int k = 0; k < blocks; ++k) {
      const double size = block_offsets(deformer, i, k, moved).norm();
      if (size > strongest) {
        strongest = size;
        drivers(i) = k + 1;
      }
    }
  }
  return drivers;
}

Eigen::VectorXi muscle_driver_labels(const model::BodyModel& model, const model::Params& params) {
  if (!model.muscles) throw Error("muscle drivers: the model '" + model.name + "' has no muscle deformer");
  const model::MuscleDeformer& deformer = *model.muscles;
  const Eigen::VectorXd b = muscle_features(params, model.num_joints());
  const Eigen::VectorXi drivers = muscle_driving_joints(deformer, b);
  const Eigen::VectorXd moved = moved_features(b, model.num_joints() - 1);
  Eigen::VectorXi labels = Eigen::VectorXi::Constant(model.num_vertices(), -1);
  Eigen::VectorXd largest = Eigen::VectorXd::Zero(model.num_vertices());
  for (int i = 0; i < deformer.num_muscles(); ++i) {
    if (drivers(i) < 0) continue;
    const Eigen::VectorXd offsets =
        deformer.decoders[i] * (deformer.A.row(i).cwiseProduct(deformer.W_m.row(i)).transpose().cwiseProduct(moved));
    const std::vector<int>& list = deformer.vertex_lists[i];
    for (size_t r = 0; r < list.size(); ++r) {
      const double size = offsets.segment<3>(3 * r).norm();
      if (size > largest(list[r])) {
        largest(list[r]) = size;
        labels(list[r]) = drivers(i);
      }
    }
  }
  return labels;
}

Eigen::VectorXi vertex_part_joints(const model::BodyModel& model) {
  Eigen::VectorXi labels = Eigen::VectorXi::Constant(model.num_vertices(), -1);
  for (int v = 0; v < model.lbs_weights.outerSize(); ++v) {
    double largest = 0.0;
    for (model::SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it) {
      if (it.value() > largest) {
        largest = it.value();
        labels(v) = static_cast<int>(it.col());
      }
    }
  }
  for (const auto& [name, ids] : model.parts) {
    for (int j = 0; j < model.num_joints(); ++j) {
      if (model.joint_names[j] != name) continue;
      for (int v : ids) labels(v) = j;
    }
  }
  return labels;
}

}  // namespace varen::learning

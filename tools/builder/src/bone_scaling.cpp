#include "varen/tools/builder/bone_scaling.h"

#include <Eigen/Geometry>
#include <string>

#include "varen/model/error.h"

namespace varen::tools {

std::vector<int> main_children(const std::vector<int>& parents) {
  const int J = static_cast<int>(parents.size());
  std::vector<int> subtree_size(J, 1);
  for (int j = J - 1; j > 0; --j) {
    if (parents[j] >= 0) subtree_size[parents[j]] += subtree_size[j];
  }
  std::vector<int> main(J, -1);
  std::vector<int> best(J, 0);
  std::vector<bool> tie(J, false);
  for (int j = 1; j < J; ++j) {
    const int p = parents[j];
    if (p < 0) continue;
    if (subtree_size[j] > best[p]) {
      best[p] = subtree_size[j];
      main[p] = j;
      tie[p] = false;
    } else if (subtree_size[j] == best[p]) {
      tie[p] = true;
    }
  }
  for (int j = 0; j < J; ++j) {
    if (tie[j]) main[j] = -1;
  }
  return main;
}

std::vector<Eigen::Matrix3d> bone_frames(const model::BodyModel& rig, const Eigen::MatrixX3d& joints) {
  const int J = rig.num_joints();
  if (joints.rows() != J) {
    throw Error("bone frames: expected " + std::to_string(J) + " joints, got " + std::to_string(joints.rows()));
  }
  if (rig.lbs_weights.rows() != rig.num_vertices() || rig.lbs_weights.cols() != J) {
    throw Error("bone frames: the rig has no V x J skinning weights");
  }
  // Centroid of the vertices each joint dominates.
  Eigen::MatrixX3d centroid = Eigen::MatrixX3d::Zero(J, 3);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(J);
  for (int v = 0; v < rig.lbs_weights.outerSize(); ++v) {
    int dominant = -1;
    double largest = 0.0;
    for (model::SparseRowMatrix::InnerIterator it(rig.lbs_weights, v); it; ++it) {
      if (it.value() > largest) {
        largest = it.value();
        dominant = static_cast<int>(it.col());
      }
    }
    if (dominant < 0) continue;
    centroid.row(dominant) += rig.v_template.row(v);
    count(dominant) += 1.0;
  }
  const std::vector<int> main = main_children(rig.parents);
  std::vector<Eigen::Matrix3d> frames(J);
  for (int j = 0; j < J; ++j) {
    Eigen::Vector3d along = Eigen::Vector3d::Zero();
    if (main[j] >= 0) along = (joints.row(main[j]) - joints.row(j)).transpose();
    if (along.norm() < 1e-9 && count(j) > 0) along = (centroid.row(j) / count(j) - joints.row(j)).transpose();
    if (along.norm() < 1e-9 && rig.parents[j] >= 0) along = (joints.row(j) - joints.row(rig.parents[j])).transpose();
    if (along.norm() < 1e-9) along = Eigen::Vector3d::UnitX();
    along.normalize();
    Eigen::Vector3d width = Eigen::Vector3d::UnitZ() - along.z() * along;
    if (width.norm() < 1e-6) width = Eigen::Vector3d::UnitX() - along.x() * along;
    width.normalize();
    frames[j].col(0) = along;
    frames[j].col(1) = width.cross(along);
    frames[j].col(2) = width;
  }
  return frames;
}

ScaledBones scale_bones(const model::BodyModel& rig, const Eigen::MatrixX3d& scales) {
  const int J = rig.num_joints();
  if (scales.rows() != J) {
    throw Error("bone scaling: expected " + std::to_string(J) + " x 3 scale factors, got " +
                std::to_string(scales.rows()));
  }
  if (!scales.allFinite() || scales.minCoeff() <= 0.0)
    throw Error("bone scaling: scale factors must be finite and positive");
  const Eigen::MatrixX3d joints = rig.J_regressor * rig.v_template;
  const std::vector<Eigen::Matrix3d> frames = bone_frames(rig, joints);

  std::vector<Eigen::Matrix3d> linear(J);
  for (int j = 0; j < J; ++j) linear[j] = frames[j] * scales.row(j).asDiagonal() * frames[j].transpose();
  ScaledBones result;
  result.joints.resize(J, 3);
  for (int j = 0; j < J; ++j) {
    const int p = rig.parents[j];
    if (p < 0) {
      result.joints.row(j) = joints.row(j);
    } else {
      result.joints.row(j) =
          result.joints.row(p) + (linear[p] * (joints.row(j) - joints.row(p)).transpose()).transpose();
    }
  }
  result.vertices.resize(rig.num_vertices(), 3);
  for (int v = 0; v < rig.num_vertices(); ++v) {
    const Eigen::Vector3d x = rig.v_template.row(v).transpose();
    Eigen::Vector3d moved = Eigen::Vector3d::Zero();
    for (model::SparseRowMatrix::InnerIterator it(rig.lbs_weights, v); it; ++it) {
      const int j = static_cast<int>(it.col());
      moved += it.value() * (result.joints.row(j).transpose() + linear[j] * (x - joints.row(j).transpose()));
    }
    result.vertices.row(v) = moved.transpose();
  }
  return result;
}

}  // namespace varen::tools

#include "varen/model/personal_shape.h"

#include <Eigen/LU>

#include "varen/model/error.h"

namespace varen::model {

BodyModel with_personal_shape(const BodyModel& model, const Eigen::MatrixX3d& displacements,
                              const std::string& source) {
  if (displacements.rows() != model.num_vertices())
    throw Error(source + ": expected " + std::to_string(model.num_vertices()) +
                " x 3 displacements (the model's vertices), got " + std::to_string(displacements.rows()) + " x 3");
  if (!displacements.allFinite()) throw Error(source + ": the displacements hold a NaN or infinite value");
  BodyModel personal = model;
  personal.personal_shape = displacements;
  return personal;
}

Eigen::MatrixX3d rest_displacements(const BodyModel& model, const Params& params, const Eigen::MatrixX3d& posed,
                                    PoseCorrectives correctives) {
  if (posed.rows() != model.num_vertices())
    throw Error("rest displacements: expected " + std::to_string(model.num_vertices()) +
                " posed vertices (the model's), got " + std::to_string(posed.rows()));
  if (!posed.allFinite()) throw Error("rest displacements: the posed vertices hold a NaN or infinite value");
  if (model.personal_shape.rows() != 0) throw Error("rest displacements: the model already has a personal shape");
  EvaluateOptions options;
  options.correctives = correctives;
  const ModelOutput output = evaluate(model, params, options);
  // Skinning is affine in the rest position for fixed joints: posed = (sum_j w_vj R_j) u + t_v.
  Eigen::MatrixX3d displacements(posed.rows(), 3);
  for (Eigen::Index v = 0; v < posed.rows(); ++v) {
    Eigen::Matrix3d blended = Eigen::Matrix3d::Zero();
    for (SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it)
      blended += it.value() * output.joint_transforms[static_cast<size_t>(it.col())].topLeftCorner<3, 3>();
    displacements.row(v) = blended.lu().solve((posed.row(v) - output.vertices.row(v)).transpose()).transpose();
  }
  return displacements;
}

}  // namespace varen::model

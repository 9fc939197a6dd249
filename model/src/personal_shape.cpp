#include "varen/model/personal_shape.h"

#include <string>
#include <vector>

#include <Eigen/LU>

#include "varen/model/error.h"
#include "varen/model/shaped_rest.h"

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

namespace {

void check_posed(const BodyModel& model, const Eigen::MatrixX3d& posed, const std::string& what) {
  if (posed.rows() != model.num_vertices())
    throw Error(what + ": expected " + std::to_string(model.num_vertices()) + " posed vertices (the model's), got " +
                std::to_string(posed.rows()));
  if (!posed.allFinite()) throw Error(what + ": the posed vertices hold a NaN or infinite value");
}

// Per vertex, the inverse of the linear part of the blended skinning of `output`'s joints.
class SkinningInverse {
 public:
  SkinningInverse(const BodyModel& model, const ModelOutput& output) : blended_(model.lbs_weights.rows()) {
    for (Eigen::Index v = 0; v < model.lbs_weights.rows(); ++v) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      for (SparseRowMatrix::InnerIterator it(model.lbs_weights, v); it; ++it)
        A += it.value() * output.joint_transforms[static_cast<size_t>(it.col())].topLeftCorner<3, 3>();
      blended_[static_cast<size_t>(v)].compute(A);
    }
  }
  // Posed-space offsets (V x 3) to rest-pose ones.
  Eigen::MatrixX3d unskin(const Eigen::MatrixX3d& offsets) const {
    Eigen::MatrixX3d rest(offsets.rows(), 3);
    for (Eigen::Index v = 0; v < offsets.rows(); ++v)
      rest.row(v) = blended_[static_cast<size_t>(v)].solve(offsets.row(v).transpose()).transpose();
    return rest;
  }

 private:
  std::vector<Eigen::PartialPivLU<Eigen::Matrix3d>> blended_;
};

}  // namespace

Eigen::MatrixX3d rest_pose_offsets(const BodyModel& model, const Params& params, const Eigen::MatrixX3d& posed,
                                   PoseCorrectives correctives) {
  check_posed(model, posed, "rest-pose offsets");
  EvaluateOptions options;
  options.correctives = correctives;
  const ModelOutput output = evaluate(model, params, options);
  return SkinningInverse(model, output).unskin(posed - output.vertices);
}

Eigen::MatrixX3d rest_displacements(const BodyModel& model, const Params& params, const Eigen::MatrixX3d& posed,
                                    PoseCorrectives correctives) {
  check_posed(model, posed, "rest displacements");
  if (model.personal_shape.rows() != 0) throw Error("rest displacements: the model already has a personal shape");
  // For fixed joints skinning is affine in the rest position: posed_v = A_v u_v + t_v, with
  // A_v = sum_j w_vj R_j. The posed translations are linear in the rest joints too, and the joints
  // are regressed from the displaced surface: with z = J_regressor * D (the joints' shift),
  //   posed_v = A_v (u_v + D_v) + t_v + (L z)_v,
  // L the response of the posed mesh to a shift of the rest joints. So D = D0 - A^-1 L z with
  // D0 = A^-1 (posed - mesh) the displacements at the shape space's joints, and
  //   (I + J_regressor A^-1 L) z = J_regressor D0,
  // one 3J x 3J system (iterating D = D0 - A^-1 L J_regressor D instead diverges where the
  // pose turns the skin far from its joints, a hanging tail).
  const int J = model.num_joints();
  EvaluateOptions options;
  options.correctives = correctives;
  const ModelOutput output = evaluate(model, params, options);
  const SkinningInverse inverse(model, output);
  const auto flat = [](const Eigen::MatrixX3d& joints) {
    return Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(joints.transpose()).data(), joints.size()));
  };
  const Eigen::MatrixX3d d0 = inverse.unskin(posed - output.vertices);

  // A^-1 L applied to a shift of the rest joints: the posed mesh with the joints moved, minus the
  // mesh without, carried back; exact because the mesh is affine in the rest joints. The
  // correctives depend on pose and betas only and cancel in the difference, so these evaluations
  // leave them out.
  ShapedRest shaped = shaped_rest(model, params.betas);
  const Eigen::MatrixX3d rest_joints = shaped.joints;
  EvaluateOptions skinning_only;
  skinning_only.correctives = PoseCorrectives::None;
  skinning_only.shaped_rest = &shaped;
  const Eigen::MatrixX3d skinned = evaluate(model, params, skinning_only).vertices;
  const auto response = [&](const Eigen::MatrixX3d& joint_shift) {
    shaped.joints = rest_joints + joint_shift;
    return inverse.unskin(evaluate(model, params, skinning_only).vertices - skinned);
  };
  // The system column by column, one unit shift of one joint coordinate each.
  Eigen::MatrixXd system = Eigen::MatrixXd::Identity(3 * J, 3 * J);
  for (int k = 0; k < 3 * J; ++k) {
    Eigen::MatrixX3d unit = Eigen::MatrixX3d::Zero(J, 3);
    unit(k / 3, k % 3) = 1.0;
    system.col(k) += flat(model.J_regressor * response(unit));
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(system);
  if (!lu.isInvertible())
    throw Error("rest displacements: the joints regressed from the displaced surface are not determined at this pose");
  const Eigen::VectorXd z = lu.solve(flat(model.J_regressor * d0));
  // z is the joints' shift in the layout of `flat` (joint by joint, x y z), so one more
  // evaluation gives A^-1 L z without keeping the 3J responses.
  const Eigen::MatrixX3d shift =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(z.data(), J, 3);
  return d0 - response(shift);
}

}  // namespace varen::model

#pragma once
// Forward evaluation of the body model and its analytic Jacobian.
//
//   v_shaped = v_template + shapedirs * betas [+ personal_shape]       (V x 3, rest pose)
//   rest_joints = J_regressor * v_shaped                               (J x 3, no correctives)
//   u = v_shaped + correctives(pose, betas)                            (muscle dv or posedirs * (R - I))
//   v = sum_j lbs_weights(v, j) * T_j * [u; 1] + transl                (linear blend skinning)
//
// T_j is joint j's rest-to-posed transform: joint 0 rotates by global_orient about its rest
// position, joint j by body_pose row j-1 relative to its parent, as in smplx. `transl` moves
// everything, joints included. Units are metres and radians; the frame is the model's.
//
// Thrown: varen::Error when `params` do not fit the model (body_pose not (J-1) x 3, more betas
// than the model has, a non-finite value), when a vertex of `vertex_subset` is outside the
// chosen resolution, when the requested correctives are absent from the model, or when
// `shaped_rest` was computed for other betas or another model.

#include <Eigen/Core>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/shaped_rest.h"

namespace varen::model {

enum class Resolution {
  Full,  // All V vertices.
  Low,   // The low-resolution vertex prefix [0, low_res_vertex_count).
};

enum class PoseCorrectives {
  Auto,             // Muscles when the model has a muscle deformer, else pose blend shapes when present, else none.
  None,             // Plain linear blend skinning of v_shaped.
  PoseBlendShapes,  // SMPL pose blend shapes: u = v_shaped + posedirs * vec(R_k - I), k = 1..J-1, row-major.
  Muscles,          // The VAREN muscle deformer (FORMATS.md section 2).
};

struct EvaluateOptions {
  // Which vertices exist: Full, or the low-resolution prefix (a faster, coarser mesh with the same skeleton).
  Resolution resolution = Resolution::Full;
  // Which pose-dependent correctives to add before skinning. Asking for one the model lacks throws.
  PoseCorrectives correctives = PoseCorrectives::Auto;
  // Vertex ids (into the full vertex numbering, all below the resolution's vertex count) to evaluate,
  // in the order wanted, repeats allowed; empty = every vertex of the resolution. Fits that only
  // need a few vertices (landmarks, a sample of the surface) should pass them: skinning, shape
  // and Jacobian cost scale with the subset. The muscle deformer still reads the whole decoder of
  // a muscle when a quarter or more of its vertices are in the subset (a column-major product
  // is cheaper than scattered rows then).
  std::vector<int> vertex_subset;
  // The rest shape at the params' betas (shaped_rest.h), computed once by a caller that
  // evaluates many times at fixed betas; nullptr: computed per call. It must be for this model
  // and for betas equal to the params' (zero-padded), else evaluation throws: a stale shape
  // would silently pose another horse. Not owned; it must outlive the calls.
  const ShapedRest* shaped_rest = nullptr;
  // evaluate_with_jacobian() only. false: the Jacobian has no betas columns
  // (ModelJacobian::layout.num_betas = 0) and their cost is saved, for fits that hold the betas.
  bool betas_jacobian = true;
};

struct ModelOutput {
  // N x 3 posed vertices (metres). Row r is vertex vertex_subset[r], or vertex r without a subset.
  Eigen::MatrixX3d vertices;
  // J x 3 posed joint positions (metres), transl included: the translation parts of joint_transforms.
  Eigen::MatrixX3d joints;
  // J world transforms of the joint frames: rotation = the joint's accumulated world rotation,
  // translation = its posed position. A point x at rest moves with joint j to
  // joint_transforms[j] * [x - rest_joints.row(j); 1].
  std::vector<Eigen::Matrix4d> joint_transforms;
  // J x 3 joint positions of the shaped model at rest (before posing, correctives and transl).
  Eigen::MatrixX3d rest_joints;
  // The correctives that were applied (Auto resolved to None, PoseBlendShapes or Muscles).
  PoseCorrectives correctives = PoseCorrectives::None;
};

// Forward evaluation. Cost for VAREN's size: docs/BENCHMARKS.md "Body model".
ModelOutput evaluate(const BodyModel& model, const Params& params, const EvaluateOptions& options = {});

// Column layout of every model Jacobian: smplx's full_pose (global_orient then body_pose, one
// axis-angle triple per joint), then transl, then all B betas of the model:
//   [3 j, 3 j + 3)            axis-angle of joint j (j = 0: global_orient; j >= 1: body_pose row j - 1)
//   [3 J, 3 J + 3)            transl
//   [3 J + 3, 3 J + 3 + B)    betas
// For VAREN (J = 38, B = 39) that is 156 columns.
struct ParameterLayout {
  int num_joints = 0;
  int num_betas = 0;

  int rotation(int joint) const { return 3 * joint; }
  int transl() const { return 3 * num_joints; }
  int betas() const { return 3 * num_joints + 3; }
  int size() const { return 3 * num_joints + 3 + num_betas; }

  static ParameterLayout of(const BodyModel& model) { return {model.num_joints(), model.num_betas()}; }
};

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Derivatives of ModelOutput::vertices and ModelOutput::joints with respect to all parameters.
// Row-major, so the 3 rows of one vertex are one contiguous 3 x P block; a Ceres cost function
// per vertex copies its parameter blocks out of it with the accessors below.
struct ModelJacobian {
  // ParameterLayout::of(model), with num_betas = 0 when EvaluateOptions::betas_jacobian is false
  // (the rotation and transl columns are the same either way).
  ParameterLayout layout;
  // (3 N) x P: row 3 r + c = coordinate c of ModelOutput::vertices row r; columns per `layout`.
  RowMatrixXd vertices;
  // (3 J) x P: row 3 j + c = coordinate c of posed joint j.
  RowMatrixXd joints;

  // A 3 x `cols` view of rows 3 r .. 3 r + 2 starting at column `col`.
  using Block = Eigen::Map<const RowMatrixXd, 0, Eigen::OuterStride<>>;
  Block vertex_block(int r, int col, int cols) const { return block(vertices, r, col, cols); }
  Block vertex_rotation(int r, int joint) const { return vertex_block(r, layout.rotation(joint), 3); }
  Block vertex_transl(int r) const { return vertex_block(r, layout.transl(), 3); }
  Block vertex_betas(int r) const { return vertex_block(r, layout.betas(), layout.num_betas); }
  Block joint_block(int j, int col, int cols) const { return block(joints, j, col, cols); }
  Block joint_rotation(int j, int joint) const { return joint_block(j, layout.rotation(joint), 3); }
  Block joint_transl(int j) const { return joint_block(j, layout.transl(), 3); }
  Block joint_betas(int j) const { return joint_block(j, layout.betas(), layout.num_betas); }

 private:
  static Block block(const RowMatrixXd& m, int r, int col, int cols) {
    return Block(m.data() + static_cast<Eigen::Index>(3 * r) * m.cols() + col, 3, cols, Eigen::OuterStride<>(m.cols()));
  }
};

// Forward evaluation plus the exact Jacobian of the vertices and joints (same ModelOutput as evaluate()). `jacobian` is
// overwritten; its storage is reused when the shapes match, so a fit can keep one across
// iterations without reallocating. It includes every dependence: skinning on every joint's
// rotation, the muscle deformer on every joint's rotation and on betas 0..1, the pose blend
// shapes on every joint's rotation, the joints (and so the skinning) on the betas; without the
// betas columns when options.betas_jacobian is false.
ModelOutput evaluate_with_jacobian(const BodyModel& model, const Params& params, const EvaluateOptions& options,
                                   ModelJacobian& jacobian);

// Helpers shared by callers that write meshes.
// The number of vertices of `resolution` (V, or low_res_vertex_count).
int vertex_count(const BodyModel& model, Resolution resolution);
// The triangles of `resolution`: faces, or faces_low (faces when the prefix is the whole mesh).
// Throws varen::Error when the model has a low-resolution prefix but no low-resolution faces.
const Eigen::MatrixX3i& faces_of(const BodyModel& model, Resolution resolution);
// What PoseCorrectives::Auto means for `model`, or `requested` itself after checking the model has it.
PoseCorrectives resolve_correctives(const BodyModel& model, PoseCorrectives requested);

}  // namespace varen::model

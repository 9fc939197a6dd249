#pragma once
// Internal steps of the forward evaluation, shared by evaluate() and evaluate_with_jacobian().
// Not installed: callers use varen/model/evaluate.h.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "varen/model/evaluate.h"

namespace varen::model::detail {

// The vertices one evaluation computes. Work is done once per distinct vertex (`ids`, in order
// of first appearance); output rows map back to them.
struct VertexSelection {
  bool is_prefix = true;         // ids == 0 .. ids.size() - 1: matrices are used through topRows().
  std::vector<int> ids;          // Distinct vertex ids.
  std::vector<int> slot;         // V entries: index into ids, or -1 when the vertex is not computed.
  std::vector<int> output_rows;  // Output row -> index into ids; empty when it is the identity.
};
VertexSelection select_vertices(const BodyModel& model, const EvaluateOptions& options);

// Checks params against the model (throws varen::Error) and returns all B betas, zero-padded.
Eigen::VectorXd checked_betas(const BodyModel& model, const Params& params);

// Axis-angle of joint j: global_orient for j = 0, body_pose row j - 1 otherwise.
Eigen::Vector3d joint_axis_angle(const Params& params, int joint);

// Rows 3 v .. 3 v + 2 for the selected v of a (3V x K) matrix: a view for a prefix, else a gathered copy.
class VertexRows {
 public:
  VertexRows(const Eigen::MatrixXd& matrix, const VertexSelection& selection);
  VertexRows(const VertexRows&) = delete;  // view_ may point into gathered_.
  VertexRows& operator=(const VertexRows&) = delete;
  Eigen::Ref<const Eigen::MatrixXd> get() const { return view_; }

 private:
  Eigen::MatrixXd gathered_;
  Eigen::Ref<const Eigen::MatrixXd> view_;
};

// J x 3 rest joints of the shaped model, J_regressor * (v_template + shapedirs * betas).
Eigen::MatrixX3d regress_joints(const BodyModel& model, const Eigen::VectorXd& betas);
// (3 J) x B derivative of the rest joints with respect to the betas, row 3 j + c.
RowMatrixXd regress_joint_shapedirs(const BodyModel& model);

// The kinematic chain at one pose.
struct Kinematics {
  std::vector<Eigen::Matrix3d> local_R;  // Rotation of each joint relative to its parent.
  std::vector<Eigen::Matrix3d> world_R;  // Accumulated rotation.
  std::vector<Eigen::Vector3d> world_t;  // Posed joint position, transl included.
  std::vector<Eigen::Vector3d> skin_t;   // world_t - world_R * rest_joint: T_j x = world_R x + skin_t.
};
Kinematics pose_chain(const BodyModel& model, const Params& params, const Eigen::MatrixX3d& rest_joints);

// options.shaped_rest, after checking it is for `model` and for `betas` (all B, as checked_betas
// returns them); nullptr when the options give none. Throws varen::Error on a mismatch.
const ShapedRest* checked_shaped_rest(const BodyModel& model, const EvaluateOptions& options,
                                      const Eigen::VectorXd& betas);
// 3U vector (vertex-major) of the selected rows of shaped.vertices.
Eigen::VectorXd selected_rest_vertices(const ShapedRest& shaped, const VertexSelection& selection);

// 3U vector (vertex-major) of the selected vertices of v_template + shapedirs * betas.
Eigen::VectorXd shaped_vertices(const BodyModel& model, const VertexSelection& selection,
                                const Eigen::Ref<const Eigen::MatrixXd>& shapedir_rows, const Eigen::VectorXd& betas);

// The 9 (J - 1) pose blend shape features vec(R_k - I), k = 1 .. J - 1, each row-major.
Eigen::VectorXd pose_feature(const Kinematics& kinematics);

// The 4 (J - 1) + 2 muscle features b: quaternions (w, x, y, z) of joints 1 .. J - 1, betas[0], betas[1].
Eigen::VectorXd muscle_feature(const Params& params, const Eigen::VectorXd& betas, int num_joints);
// Adds the muscle offsets dv of the selected vertices to `rest` (3U, vertex-major).
void add_muscle_offsets(const MuscleDeformer& muscles, const VertexSelection& selection, const Eigen::VectorXd& feature,
                        Eigen::VectorXd& rest);

// The derivative of one vertex's corrective offset du, 3 x (3 (J - 1) + 2): column 3 (k - 1) + a
// is d/dtheta_k[a] for k = 1 .. J - 1, the last two are d/dbetas[0] and d/dbetas[1].
struct CorrectiveRows {
  const double* base;
  Eigen::Index row_stride;
  Eigen::Index col_stride;
  double operator()(int c, int col) const { return base[c * row_stride + col * col_stride]; }
};

// Writes d(posedirs * feature)/d(axis-angle of joint k), k = 1 .. J - 1, of all selected vertices
// into rows 3 u .. 3 u + 2, columns layout.rotation(k) of `rest_jacobian` (3U x P).
void set_pose_blend_shape_derivatives(const Params& params, const Eigen::Ref<const Eigen::MatrixXd>& posedir_rows,
                                      const ParameterLayout& layout, RowMatrixXd& rest_jacobian);

// Calls visit(u, rows) once for every selected vertex u that lies in a muscle, with the
// derivative of its muscle offset. Vertices come muscle by muscle (the decoders' row order), so
// the decoder rows a vertex needs are in cache. Muscle vertex lists are disjoint (validate()).
void visit_muscle_offset_derivatives(const MuscleDeformer& muscles, const VertexSelection& selection,
                                     const Params& params, int num_joints,
                                     const std::function<void(int, const CorrectiveRows&)>& visit);

// Skins the selected rest vertices (3U) into output rows.
Eigen::MatrixX3d skin(const BodyModel& model, const VertexSelection& selection, const Kinematics& kinematics,
                      const Eigen::VectorXd& rest);

// Fills joints, joint_transforms, rest_joints and correctives of `output`.
void fill_skeleton_output(const Kinematics& kinematics, const Eigen::MatrixX3d& rest_joints,
                          PoseCorrectives correctives, ModelOutput& output);

}  // namespace varen::model::detail

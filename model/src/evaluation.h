#pragma once
// Internal steps of the forward evaluation, shared by evaluate() and evaluate_with_jacobian().
// Not installed: callers use varen/model/evaluate.h.

#include <Eigen/Core>
#include <vector>

#include "varen/model/evaluate.h"

namespace varen::model::detail {

// The vertices one evaluation computes. Work is done once per distinct vertex (`ids`, in order
// of first appearance); output rows map back to them.
struct VertexSelection {
  bool is_prefix = true;          // ids == 0 .. ids.size() - 1: matrices are used through topRows().
  std::vector<int> ids;           // Distinct vertex ids.
  std::vector<int> slot;          // V entries: index into ids, or -1 when the vertex is not computed.
  std::vector<int> output_rows;   // Output row -> index into ids; empty when it is the identity.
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

// 3U vector (vertex-major) of the selected vertices of v_template + shapedirs * betas.
Eigen::VectorXd shaped_vertices(const BodyModel& model, const VertexSelection& selection,
                                const Eigen::Ref<const Eigen::MatrixXd>& shapedir_rows, const Eigen::VectorXd& betas);

// The 9 (J - 1) pose blend shape features vec(R_k - I), k = 1 .. J - 1, each row-major.
Eigen::VectorXd pose_feature(const Kinematics& kinematics);

// The 4 (J - 1) + 2 muscle features b: quaternions (w, x, y, z) of joints 1 .. J - 1, betas[0], betas[1].
Eigen::VectorXd muscle_feature(const Params& params, const Eigen::VectorXd& betas, int num_joints);
// Adds the muscle offsets dv of the selected vertices to `rest` (3U, vertex-major).
void add_muscle_offsets(const MuscleDeformer& muscles, const VertexSelection& selection,
                        const Eigen::VectorXd& feature, Eigen::VectorXd& rest);

// Skins the selected rest vertices (3U) into output rows.
Eigen::MatrixX3d skin(const BodyModel& model, const VertexSelection& selection, const Kinematics& kinematics,
                      const Eigen::VectorXd& rest);

// Fills joints, joint_transforms, rest_joints and correctives of `output`.
void fill_skeleton_output(const Kinematics& kinematics, const Eigen::MatrixX3d& rest_joints,
                          PoseCorrectives correctives, ModelOutput& output);

}  // namespace varen::model::detail

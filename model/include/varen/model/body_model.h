#pragma once
// The SMPL-family articulated body model (VAREN, hSMAL, SMAL and the toolkit's default horse).
//
// Conventions, used by every module:
//  - units are metres; the arrays are in the canonical frame, x forward, y up, the horse's left
//    at -z (the default horse's frame, standing on y = 0): a model whose file uses another frame
//    is rotated into it when it loads (model_frame.h), and own_to_canonical records how;
//  - V vertices, J joints (joint 0 is the root), B shape coefficients (betas);
//  - vertex-major stacking: row 3*v + c of any (3V x K) matrix is coordinate c of vertex v;
//  - the low-resolution mesh is the vertex prefix [0, low_res_vertex_count).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace varen::model {

// The learned per-muscle deformer of VAREN (paper Eq. 3-5; FORMATS.md section 2).
// With P = 4 (J - 1) + 2 pose-and-shape features (one unit quaternion w,x,y,z per non-root
// joint, then betas[0] and betas[1]) and M muscles:
//   M = A o W_m (elementwise), beta_m,i = M_i o b (elementwise, a P-vector per muscle),
//   dv[I_i] = reshape(D_i * beta_m,i, n_i x 3).
struct MuscleDeformer {
  Eigen::MatrixXd A;    // M x P selection/weighting matrix.
  Eigen::MatrixXd W_m;  // M x P learned weights.
  // I_i: vertex ids of muscle i, in the ROW ORDER of its decoder (not necessarily ascending).
  std::vector<std::vector<int>> vertex_lists;
  // D_i: (3 n_i) x P decoder of muscle i, row 3*r + c = coordinate c of vertex_lists[i][r].
  // A muscle with no vertices has a 0 x P decoder.
  std::vector<Eigen::MatrixXd> decoders;

  int num_muscles() const { return static_cast<int>(vertex_lists.size()); }
  int num_features() const { return static_cast<int>(A.cols()); }
};

using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct BodyModel {
  std::string name;  // e.g. "VAREN", "horse-default".

  Eigen::MatrixX3d v_template;   // V x 3 rest-pose template.
  Eigen::MatrixX3i faces;        // F x 3 full-resolution triangles (indices into V).
  Eigen::MatrixX3i faces_low;    // F_low x 3 triangles over the low-res prefix; 0 rows when absent.
  int low_res_vertex_count = 0;  // Size of the low-resolution vertex prefix (== V when there is none).

  Eigen::MatrixXd shapedirs;             // (3V) x B linear shape space.
  // J x V; joints = J_regressor * (v_template + shapedirs * betas + personal_shape).
  SparseRowMatrix J_regressor;
  SparseRowMatrix lbs_weights;           // V x J skinning weights; rows sum to one.
  std::vector<int> parents;              // J entries; parents[0] == -1 and 0 <= parents[j] < j (checked by validate).
  std::vector<std::string> joint_names;  // J names (VAREN: Pelvis, Spine, ..., REar).

  std::map<std::string, std::vector<int>> parts;  // Part name -> vertex ids.
  Eigen::VectorXi muscle_labels;                  // V muscle index per vertex (-1: none); may be empty.
  std::map<std::string, int> landmarks;           // Landmark name -> vertex id.
  std::vector<int> fixed_vertices;                // Vertices the model-free refinement keeps fixed.

  Eigen::MatrixXd posedirs;  // (3V) x 9(J-1) SMPL pose blend shapes; 0 columns when absent.
  // V x 3 rest-pose displacements of one horse (its personal shape, model/personal_shape.h),
  // added to the shaped template before the joints are regressed; 0 rows when absent. Never read
  // from or written to a model file.
  Eigen::MatrixX3d personal_shape;
  std::optional<MuscleDeformer> muscles;

  // C with v_canonical = C v_own: how the arrays above were rotated from the file's own frame (a
  // proper signed axis permutation; identity for a file in the canonical frame). Parameters are
  // read and written in the own frame through it (model_frame.h).
  Eigen::Matrix3d own_to_canonical = Eigen::Matrix3d::Identity();
  // The frame a file declares for its arrays (the model archive's meta "axes", e.g.
  // "x-forward,z-up"), set by the reader and consumed by prepare_model (model/io/model_preparation.h),
  // which rotates the arrays and clears it; empty when the file declares none.
  std::string declared_axes;

  int num_vertices() const { return static_cast<int>(v_template.rows()); }
  int num_joints() const { return static_cast<int>(parents.size()); }
  int num_betas() const { return static_cast<int>(shapedirs.cols()); }
  bool has_pose_blend_shapes() const { return posedirs.cols() > 0; }
  bool has_muscles() const { return muscles.has_value(); }

  // Index of the joint called `name`; throws varen::Error listing the known names when absent.
  int joint_index(const std::string& name) const;
  // Vertex id of landmark `name`; throws varen::Error listing the known landmarks when absent.
  int landmark_vertex(const std::string& name) const;

  // Checks every array against V, J, B and the muscle shapes; throws varen::Error naming
  // `source` (a file name) and the offending field. Loaders call this before returning.
  void validate(const std::string& source) const;
};

// The pose and shape of one model instance, named as in smplx.
struct Params {
  Eigen::Vector3d global_orient = Eigen::Vector3d::Zero();  // Root rotation, axis-angle (radians).
  Eigen::Vector3d transl = Eigen::Vector3d::Zero();         // Root translation (metres).
  Eigen::MatrixX3d body_pose;  // (J-1) x 3 axis-angle of joints 1..J-1 relative to their parents.
  Eigen::VectorXd betas;       // B shape coefficients (missing trailing ones count as zero).

  // Zero pose and shape for `model`.
  static Params zero(const BodyModel& model);
};

}  // namespace varen::model

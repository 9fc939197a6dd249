#include "varen/model/model_frame.h"

#include <cmath>

#include "varen/model/error.h"
#include "varen/model/math_constants.h"
#include "varen/model/rotation.h"

namespace varen::model {
namespace {

const char kAxisLetters[] = "xyz";

Eigen::Vector3d axis_vector(int axis, int sign) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v[axis] = sign;
  return v;
}

bool is_signed_permutation(const Eigen::Matrix3d& C) {
  for (int r = 0; r < 3; ++r) {
    int nonzero = 0;
    for (int c = 0; c < 3; ++c) {
      if (C(r, c) == 0.0) continue;
      if (std::abs(C(r, c)) != 1.0) return false;
      ++nonzero;
    }
    if (nonzero != 1) return false;
  }
  return (C.transpose() * C).isIdentity(0.0) && C.determinant() > 0.0;
}

// The mean rest position of the joints of `names` that `model` has; nothing when it has none.
std::optional<Eigen::Vector3d> mean_joint(const BodyModel& model, const Eigen::MatrixX3d& joints,
                                          const std::vector<std::string>& names) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const std::string& name : names)
    for (size_t j = 0; j < model.joint_names.size(); ++j)
      if (model.joint_names[j] == name) sum += joints.row(static_cast<Eigen::Index>(j)).transpose(), ++count;
  if (count == 0) return std::nullopt;
  return Eigen::Vector3d(sum / count);
}

// The signed axis nearest `direction`, or an error naming the angle when it is too far from all.
std::pair<int, int> snap_to_axis(const Eigen::Vector3d& direction, double max_angle_deg, const std::string& what,
                                 const std::string& source) {
  const double norm = direction.norm();
  if (!(norm > 1e-9)) throw file_error(source, "cannot detect the model's " + what + " axis: its joints coincide");
  Eigen::Index axis = 0;
  direction.cwiseAbs().maxCoeff(&axis);
  const double cosine = std::abs(direction[axis]) / norm;
  const double angle = std::acos(std::min(1.0, cosine)) * 180.0 / kPi;
  if (angle > max_angle_deg)
    throw file_error(source, "the skeleton's " + what + " direction is " + std::to_string(angle) +
                                 " degrees from the nearest axis (at most " + std::to_string(max_angle_deg) +
                                 " is accepted); declare the frame with --model-axes");
  return {static_cast<int>(axis), direction[axis] > 0.0 ? 1 : -1};
}

// P for the muscle features: b_own = P b_canonical, with the quaternion vector part of every
// joint mapped by C^T and w and the betas unchanged. P is a signed permutation too.
Eigen::MatrixXd feature_map(const Eigen::Matrix3d& C, int num_features) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(num_features, num_features);
  for (int k = 0; 4 * k + 4 <= num_features - 2; ++k) P.block<3, 3>(4 * k + 1, 4 * k + 1) = C.transpose();
  return P;
}

Eigen::MatrixXd rotate_vertex_rows(const Eigen::MatrixXd& rows, const Eigen::Matrix3d& C) {
  Eigen::MatrixXd rotated(rows.rows(), rows.cols());
  for (Eigen::Index v = 0; 3 * v < rows.rows(); ++v) rotated.middleRows<3>(3 * v) = C * rows.middleRows<3>(3 * v);
  return rotated;
}

Eigen::Vector3d rest_root_joint(const BodyModel& model, const Eigen::VectorXd& betas) {
  Eigen::Vector3d root = Eigen::Vector3d::Zero();
  const Eigen::Index B = std::min<Eigen::Index>(betas.size(), model.num_betas());
  for (SparseRowMatrix::InnerIterator it(model.J_regressor, 0); it; ++it) {
    const Eigen::Index v = it.col();
    Eigen::Vector3d shaped = model.v_template.row(v).transpose();
    if (B > 0) shaped += model.shapedirs.middleRows<3>(3 * v).leftCols(B) * betas.head(B);
    root += it.value() * shaped;
  }
  return root;
}

}  // namespace

bool ModelAxes::operator==(const ModelAxes& other) const {
  return forward_axis == other.forward_axis && forward_sign == other.forward_sign && up_axis == other.up_axis &&
         up_sign == other.up_sign;
}

ModelAxes canonical_axes() { return ModelAxes{}; }

ModelAxes parse_model_axes(const std::string& text, const std::string& field) {
  const auto bad = [&](const std::string& why) {
    return Error(field + ": expected two axes such as x-forward,z-up (" + why + "), got '" + text + "'");
  };
  const size_t comma = text.find(',');
  if (comma == std::string::npos) throw bad("no comma");
  std::optional<std::pair<int, int>> forward, up;
  for (const std::string& item : {text.substr(0, comma), text.substr(comma + 1)}) {
    size_t at = 0;
    int sign = 1;
    if (at < item.size() && (item[at] == '-' || item[at] == '+')) sign = item[at++] == '-' ? -1 : 1;
    if (at >= item.size() || item[at] < 'x' || item[at] > 'z') throw bad("an axis is x, y or z");
    const int axis = item[at] - 'x';
    const std::string role = item.substr(at + 1);
    if (role != "-forward" && role != "-up") throw bad("each axis is -forward or -up");
    auto& slot = role == "-forward" ? forward : up;
    if (slot) throw bad("each role once");
    slot = std::make_pair(axis, sign);
  }
  if (!forward || !up) throw bad("one forward and one up");
  if (forward->first == up->first) throw bad("two different axes");
  return ModelAxes{forward->first, forward->second, up->first, up->second};
}

std::string model_axes_name(const ModelAxes& axes) {
  const auto name = [](int axis, int sign) { return std::string(sign < 0 ? "-" : "") + kAxisLetters[axis]; };
  return name(axes.forward_axis, axes.forward_sign) + "-forward," + name(axes.up_axis, axes.up_sign) + "-up";
}

Eigen::Matrix3d canonical_rotation(const ModelAxes& axes) {
  const Eigen::Vector3d forward = axis_vector(axes.forward_axis, axes.forward_sign);
  const Eigen::Vector3d up = axis_vector(axes.up_axis, axes.up_sign);
  Eigen::Matrix3d C;
  C.row(0) = forward.transpose();
  C.row(1) = up.transpose();
  C.row(2) = forward.cross(up).transpose();
  return C;
}

ModelAxes axes_of_rotation(const Eigen::Matrix3d& C) {
  if (!is_signed_permutation(C)) throw Error("the model frame's rotation is not a proper signed axis permutation");
  ModelAxes axes;
  for (int c = 0; c < 3; ++c) {
    if (C(0, c) != 0.0) axes.forward_axis = c, axes.forward_sign = C(0, c) > 0.0 ? 1 : -1;
    if (C(1, c) != 0.0) axes.up_axis = c, axes.up_sign = C(1, c) > 0.0 ? 1 : -1;
  }
  return axes;
}

std::optional<ModelAxes> detect_model_axes(const BodyModel& model, const AxisDetectionOptions& options,
                                           const std::string& source) {
  const Eigen::MatrixX3d joints = model.J_regressor * model.v_template;
  const auto up_from = mean_joint(model, joints, options.up_from), up_to = mean_joint(model, joints, options.up_to);
  const auto forward_from = mean_joint(model, joints, options.forward_from),
             forward_to = mean_joint(model, joints, options.forward_to);
  if (!up_from || !up_to || !forward_from || !forward_to) return std::nullopt;
  const Eigen::Vector3d up = *up_to - *up_from;
  // Only the part of forward across up: a horse's head is higher than its tail root.
  const Eigen::Vector3d along = *forward_to - *forward_from;
  const Eigen::Vector3d forward = along - along.dot(up) / std::max(up.squaredNorm(), 1e-300) * up;
  const auto [up_axis, up_sign] = snap_to_axis(up, options.max_axis_angle_deg, "up", source);
  const auto [forward_axis, forward_sign] = snap_to_axis(forward, options.max_axis_angle_deg, "forward", source);
  if (up_axis == forward_axis)
    throw file_error(source, "the skeleton's up and forward directions snap to the same axis; declare the frame "
                             "with --model-axes");
  return ModelAxes{forward_axis, forward_sign, up_axis, up_sign};
}

BodyModel rotate_model(const BodyModel& model, const Eigen::Matrix3d& C) {
  if (!is_signed_permutation(C)) throw Error("rotate_model: expected a proper signed axis permutation");
  BodyModel rotated = model;
  rotated.v_template = model.v_template * C.transpose();
  rotated.shapedirs = rotate_vertex_rows(model.shapedirs, C);
  if (model.personal_shape.rows() > 0) rotated.personal_shape = model.personal_shape * C.transpose();
  if (model.has_pose_blend_shapes()) {
    // feature_own = (C^T (x) C^T) feature_canonical for row-major vec(R - I), R_own = C^T R C.
    Eigen::Matrix<double, 9, 9> kron;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) kron.block<3, 3>(3 * a, 3 * b) = C(b, a) * C.transpose();
    Eigen::MatrixXd posedirs = rotate_vertex_rows(model.posedirs, C);
    for (Eigen::Index k = 0; 9 * k < posedirs.cols(); ++k)
      posedirs.middleCols<9>(9 * k) = Eigen::MatrixXd(posedirs.middleCols<9>(9 * k) * kron);
    rotated.posedirs = posedirs;
  }
  if (model.muscles) {
    MuscleDeformer& muscles = *rotated.muscles;
    const Eigen::MatrixXd P = feature_map(C, muscles.num_features());
    const Eigen::MatrixXd unsigned_P = P.cwiseAbs();
    // D (M o P b) = (D P) ((|P|^T M) o b) for a signed permutation P.
    muscles.A = model.muscles->A * unsigned_P;
    muscles.W_m = model.muscles->W_m * unsigned_P;
    for (Eigen::MatrixXd& decoder : muscles.decoders)
      if (decoder.rows() > 0) decoder = rotate_vertex_rows(decoder * P, C);
  }
  rotated.own_to_canonical = C * model.own_to_canonical;
  return rotated;
}

Params params_in_own_frame(const BodyModel& model, const Params& params) {
  const Eigen::Matrix3d& C = model.own_to_canonical;
  if (C.isIdentity(0.0)) return params;
  Params own = params;
  own.global_orient = axis_angle(Eigen::Matrix3d(rotation_matrix(params.global_orient) * C));
  for (Eigen::Index j = 0; j < params.body_pose.rows(); ++j)
    own.body_pose.row(j) = (C.transpose() * params.body_pose.row(j).transpose()).transpose();
  const Eigen::Vector3d root = rest_root_joint(model, params.betas);
  own.transl = params.transl + root - C.transpose() * root;
  return own;
}

Params params_from_own_frame(const BodyModel& model, const Params& own) {
  const Eigen::Matrix3d& C = model.own_to_canonical;
  if (C.isIdentity(0.0)) return own;
  Params params = own;
  params.global_orient = axis_angle(Eigen::Matrix3d(rotation_matrix(own.global_orient) * C.transpose()));
  for (Eigen::Index j = 0; j < own.body_pose.rows(); ++j)
    params.body_pose.row(j) = (C * own.body_pose.row(j).transpose()).transpose();
  const Eigen::Vector3d root = rest_root_joint(model, own.betas);
  params.transl = own.transl - root + C.transpose() * root;
  return params;
}

}  // namespace varen::model

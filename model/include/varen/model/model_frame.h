#pragma once
// The model frame: which of a model file's axes is forward and which is up, and the rotation
// that brings a model into the toolkit's canonical frame (x forward, y up, z = x cross y, so the
// horse's right is +z and its left -z: the default horse's frame).
//
// Every step of the toolkit (rigid search, landmark rules, floor and handler logic, post-clean
// boxes, quality checks, simulator, renderer views) assumes the canonical frame, so a model whose
// file uses another one (the official VAREN: x forward, z up) is rotated once, when it loads, by
// a proper signed axis permutation C (v_canonical = C v_own). For such a C the rotation is exact
// for every array of the model, the muscle deformer included (see rotate_model). Parameters stay
// in the model's OWN frame on disk (params_in_own_frame / params_from_own_frame), so a params
// file works with the official Python code as it is.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "varen/model/body_model.h"

namespace varen::model {

// A frame named by its forward and up axes: axis 0, 1, 2 is x, y, z; sign +1 or -1.
struct ModelAxes {
  int forward_axis = 0;
  int forward_sign = 1;
  int up_axis = 1;
  int up_sign = 1;

  bool operator==(const ModelAxes& other) const;
  bool operator!=(const ModelAxes& other) const { return !(*this == other); }
};

// The canonical frame's axes: x forward, y up.
ModelAxes canonical_axes();

// Parses "x-forward,z-up" (either order; axes x, y, z, optionally signed: "-z-forward" is
// "forward along -z"). Throws varen::Error naming `field` when the text is not two different
// axes, one forward and one up.
ModelAxes parse_model_axes(const std::string& text, const std::string& field);

// "x-forward,y-up", "-x-forward,z-up": the text parse_model_axes reads.
std::string model_axes_name(const ModelAxes& axes);

// C, the 3 x 3 proper signed permutation with C * forward = +x and C * up = +y (own frame to
// canonical frame); its rows are forward, up and forward x up in own coordinates.
Eigen::Matrix3d canonical_rotation(const ModelAxes& axes);

// The axes of the own frame whose canonical_rotation is `C`. Throws varen::Error when C is not a
// proper signed permutation.
ModelAxes axes_of_rotation(const Eigen::Matrix3d& C);

// How the frame is detected from the skeleton's rest joints: up is the direction from the mean
// of `up_from` (the hooves' joints) to the mean of `up_to` (withers: spine and scapula joints),
// forward from the mean of `forward_from` (tail joints) to the mean of `forward_to` (the head).
// Forward is taken perpendicular to up. Joint names absent from a model are skipped; a group
// with no joint of the model makes the frame undetectable.
struct AxisDetectionOptions {
  std::vector<std::string> up_from, up_to, forward_from, forward_to;
  // The detected directions must lie within this angle of a coordinate axis (degrees): a model
  // whose skeleton is turned between the axes is refused rather than rotated approximately,
  // since only a signed permutation carries the muscle deformer over exactly.
  double max_axis_angle_deg = 30.0;
};

// The detected frame, or nothing when `options` name no joint of `model` in one of its groups.
// Throws varen::Error naming `source` when a direction is degenerate or farther than
// max_axis_angle_deg from every axis (the message gives the angle and suggests declaring the axes).
std::optional<ModelAxes> detect_model_axes(const BodyModel& model, const AxisDetectionOptions& options,
                                           const std::string& source);

// `model` with every array expressed in the frame v' = C v: v_template, shapedirs and posedirs
// rows per vertex; posedirs' columns of each joint (vec(R - I), row-major) by C (x) C; the muscle
// deformer's quaternion features (w, x, y, z per joint) by permuting and sign-flipping the
// vector-part columns of A, W_m and the decoders (signs go to the decoders, so A o W_m keeps its
// zeros) and the decoders' rows by C; personal_shape rows by C. Joints, weights, parts and
// landmarks are unchanged. own_to_canonical becomes C * model.own_to_canonical. Exact (no
// rounding) for a signed permutation; throws varen::Error for any other C.
BodyModel rotate_model(const BodyModel& model, const Eigen::Matrix3d& C);

// The same instance in the model's own frame: global_orient R_own = R * C, body_pose C^T R C for
// every joint (axis-angle: C^T theta), and transl moved so that the posed surface is the same
// points (it depends on the rest root joint, so on the betas). Identity when the model is in
// its own frame (own_to_canonical = I).
Params params_in_own_frame(const BodyModel& model, const Params& params);
// The inverse of params_in_own_frame: own-frame parameters (a file's) for `model`'s canonical arrays.
Params params_from_own_frame(const BodyModel& model, const Params& own);

}  // namespace varen::model

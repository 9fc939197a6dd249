#pragma once
// Annealing schedules: the list of stages a fit runs (paper section 3.1), read from JSON
// (share/configs/prototype.json, share/configs/tracking.json; schema in docs/FORMATS.md
// "Registration schedules"). Joints are named, never numbered.
//
//   { "pose_prior_epsilon": 0.05,                       radians, smooth-L1 knee (priors.h)
//     "joint_prior_weights": { "Tail1": 10, "LFLeg2": [3, 3, 0.3] },  multiplies pose_prior per joint
//                         (one number, or one per axis-angle component x, y, z); others 1
//     "robust_loss": "none" | "huber" | "cauchy" | "soft_l1",  "robust_scale_mm": 10,
//     "landmark_tolerance_mm": 0,                        a landmark this close costs nothing
//     "stages": [ { "name": "rigid",
//                   "free": ["global_orient", "transl", "body_pose", "betas", "<joint name>", ...],
//                   "resolution": "low" | "full",
//                   "outer_iterations": 3,          correspondence updates at most
//                   "tolerance_mm": 0,              stop once no vertex moves more (0: never)
//                   "max_iterations": 10,           Ceres iterations per update
//                   "weights": { "scan_to_mesh": 1, "mesh_to_scan": 1, "landmarks": 10,
//                                "shape_prior": 1, "pose_prior": 10 },
//                   "max_distance_mm": 50, "max_normal_angle_deg": 60, "scan_samples": 4000,
//                   "mesh_samples": 0, "robust_scale_mm": 50, "scan_to_mesh_point_to_plane": false }, ... ],
//     "acceptance": { "max_scan_to_mesh_mm": 150, "max_landmark_distance_mm": 100 } }   fit_acceptance.h
//
// Energies (units chosen so weights are of order one): a data term with weight w contributes
// w * mean over its correspondences of |d|^2 with d in millimetres; the shape prior w * |betas|^2;
// the pose prior w * sum over body joints and components of joint_weight * rho(x - reference).

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/registration/fit_acceptance.h"
#include "varen/registration/limb_restarts.h"

namespace varen::registration {

struct TermWeights {
  double scan_to_mesh = 0.0;  // Scan points to the posed surface.
  double mesh_to_scan = 0.0;  // Model vertices to their nearest scan points (point-to-plane with scan normals).
  double landmarks = 0.0;     // Model landmark vertices to the annotated points.
  double shape_prior = 0.0;   // Squared betas.
  double pose_prior = 0.0;    // Smooth L1 of body_pose against the reference pose.
};

struct Stage {
  std::string name;
  TermWeights weights;
  bool free_global_orient = false;
  bool free_transl = false;
  bool free_betas = false;
  std::vector<int> free_joints;  // Body joints (1..J-1) whose rotation is optimised.
  model::Resolution resolution = model::Resolution::Low;
  int outer_iterations = 3;  // Correspondence updates at most; each re-poses the model and re-matches.
  // The stage stops updating the correspondences once no vertex of the model (at the stage's
  // resolution) moved more than this in an update (metres); 0 runs every update. A frame
  // that barely moved since its predecessor settles in one or two updates, while a galloping
  // leg that moved centimetres keeps its updates to close in.
  double tolerance = 0.0;
  int max_iterations = 10;     // Ceres iterations per update.
  double max_distance = 0.05;  // Metres: mesh-to-scan cut-off.
  // Pairs of either data term whose normals (the scan's and the surface's) differ by more are dropped
  // (degrees); checked only when the scan has normals.
  double max_normal_angle_deg = 60.0;
  int scan_samples = 4000;  // Scan points used by scan-to-mesh (evenly strided; 0 = all).
  // Model vertices used by mesh-to-scan (evenly strided over the stage's resolution; 0 = all).
  // Full-resolution stages need not match all 14k vertices: the Ceres cost grows with the
  // residual count, and a few thousand spread vertices pin the pose as well.
  int mesh_samples = 0;
  // Robust scale of this stage's data terms (metres); 0 = the schedule's robust_scale. Early
  // stages want a wide one, so a limb that moved far since the start still pulls; late stages a
  // narrow one, so leftovers do not.
  double robust_scale = 0.0;
  // Scan-to-mesh as the distance along the closest face's normal (point-to-plane, one residual)
  // instead of to the closest surface point (point-to-point). A closest-point pair holds the model
  // where it is along the surface for a whole Ceres solve, so point-to-point slides a start that is
  // off only part of the way per correspondence update; the normal distance is the true distance to
  // first order and converges in a few updates. The face normal is the one at the correspondence
  // update, fixed during the solve; a degenerate face falls back to point-to-point.
  bool scan_to_mesh_point_to_plane = false;
};

// Robust losses of the data terms, applied as weights of each correspondence fixed for one Ceres
// solve (iteratively reweighted least squares): with u = d / scale, the weight is rho'(u^2) of
// Ceres' loss of the same name: none 1, huber min(1, 1/u), cauchy 1 / (1 + u^2),
// soft_l1 1 / sqrt(1 + u^2). The correspondences change every outer iteration anyway, so
// reweighting there costs nothing and keeps the one-evaluation cost function (model_point_cost.h).
enum class RobustLoss { None, Huber, Cauchy, SoftL1 };

// The weight above for a correspondence at `distance` (metres) with `scale` (metres, > 0).
double robust_weight(RobustLoss loss, double distance, double scale);

struct Schedule {
  std::string source;  // File it came from (for messages).
  std::vector<Stage> stages;
  // J entries (index 0 unused), default (1, 1, 1): the pose prior's weight of each axis-angle
  // component of the joint, in the canonical frame (x forward, y up, z to the horse's right). A
  // hanging leg flexes about z and twists about y, so [3, 3, 0.3] lets it swing and holds its
  // twist and sideways turn.
  std::vector<Eigen::Vector3d> joint_prior_weights;
  double pose_prior_epsilon = 0.05;             // Radians.
  RobustLoss robust_loss = RobustLoss::Cauchy;  // Of the data terms.
  double robust_scale = 0.01;                   // Metres.
  // Metres: how far a landmark vertex may be from its annotation at no cost (PointTarget::slack);
  // beyond it the term grows with the distance past it. An annotation says where a point of the
  // animal is to within the annotator's and the landmark definition's uncertainty, a few
  // centimetres on a horse the model did not make; held any closer, the landmarks bend the body
  // onto themselves against the scan. 0 pulls every landmark onto its annotation.
  double landmark_tolerance = 0.0;
  // Tracking only: restarts of a frame whose limb landed away from the scan (limb_restarts.h);
  // trigger 0, the default, restarts nothing.
  LimbRestarts limb_restarts;
  FitAcceptance acceptance;  // When a finished fit counts as failed.
};

// Reads and checks a schedule for `model`. Throws varen::Error naming `path` and the key
// (e.g. "stages[1].free") for invalid JSON or a repeated key (json_config.h), an unknown key, term or joint name, a
// wrong type, or a value out of range.
Schedule read_schedule(const std::string& path, const model::BodyModel& model);
Schedule parse_schedule(const nlohmann::json& document, const std::string& source, const model::BodyModel& model);

// The shipped schedules: share/configs/<name>.json in the source tree (name: "prototype" or "tracking").
std::string shipped_schedule_path(const std::string& name);

}  // namespace varen::registration

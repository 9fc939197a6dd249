#pragma once
// Restarts of a tracked fit whose limb landed away from the scan. Tracking starts each frame from
// the last, and its correspondences reach a limited distance (the wide stage's cut-off): a leg of
// a gallop that swung or folded half a metre since the last frame, or in the first frame since the
// prototype's standing pose, finds no scan points of its own and stays where it started, or
// settles on the other leg's. When a limb's vertices lie far from the scan, its joints are turned
// one at a time, top down, through a few angles each, keeping each turn that makes the mesh
// explain the scan better (a truncated symmetric Chamfer distance of the low-resolution mesh and
// a sample of the scan, no fit: one evaluation of the model each); the frame is then fitted again
// from the best such start, and that fit is kept when it explains the scan better than the
// first. Units: metres and radians.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/evaluate.h"
#include "varen/registration/correspondences.h"

namespace varen::registration {

// One limb and the turns its joints are searched through.
struct LimbRestart {
  // Body joints (>= 1) of the limb, top first. The last one's vertices (it and the joints below
  // it: a leg's cannon and hoof) decide whether the limb is restarted: the scanner sees them from
  // every side, where the top of a leg joins the body in places no camera reaches.
  std::vector<int> joints;
  // Per joint, radians added to its `axis` component, one candidate each.
  std::vector<std::vector<double>> angles;
  int axis = 2;  // Axis-angle component turned, 0..2: x, y, z of the canonical frame.
};

struct LimbRestarts {
  // A limb whose end's vertices lie a mean farther than this from the scan is restarted; 0: never.
  double trigger = 0.0;
  // Distances count up to this in the comparison of fits, so a scan leftover or a hidden part
  // weighs no more than a missed limb.
  double cap = 0.05;
  int passes = 2;  // Sweeps down each limb's joints.
  // Scan points the comparison uses, strided over the scan (0: all). The search compares the
  // low-resolution mesh against them: a missed leg moves its distance by centimetres either way.
  int scan_samples = 4000;
  std::vector<LimbRestart> limbs;
};

// Vertices whose largest skinning weight is on `joint` or a joint below it. Throws varen::Error
// when `joint` is not a joint of `model`.
std::vector<int> limb_vertices(const model::BodyModel& model, int joint);

// Mean distance from each row of `vertices` to its nearest scan point, over the rows `subset`.
double mean_distance_to_scan(const Eigen::MatrixX3d& vertices, const std::vector<int>& subset, const ScanIndex& scan);

// How well a mesh explains a scan: the mean over the mesh's vertices of the distance to the
// nearest scan point plus the mean over the scan points of the distance to the nearest vertex,
// each distance capped at `cap`. Lower is better; 0 only when every vertex lies on a scan point
// and every scan point on a vertex.
double truncated_chamfer(const Eigen::MatrixX3d& vertices, const ScanIndex& scan, double cap);

// Every k-th row of `points`, k the smallest stride that leaves at most `count` (all when count is
// 0 or not below the row count).
Eigen::MatrixX3d strided_points(const Eigen::MatrixX3d& points, int count);

// The score the restarts compare fits by: truncated_chamfer of the low-resolution mesh of
// `params` against `sample` (a ScanIndex of strided_points of the scan), capped at `cap`.
double restart_score(const model::BodyModel& model, const model::Params& params, const ScanIndex& sample, double cap,
                     model::PoseCorrectives correctives = model::PoseCorrectives::Auto);

// What the search down the limbs found.
struct LimbSearch {
  model::Params start;             // The best start: the landed params when nothing explains the scan better.
  double landed_score = 0.0;       // restart_score of the landed params (metres).
  double start_score = 0.0;        // ... of `start`; < landed_score when a better start was found.
  std::vector<std::string> limbs;  // The limbs searched (past the trigger), by their top joint's name.
};

// The search of the restarts: for each limb whose end (its low-resolution vertices) lies a mean
// farther than restarts.trigger from `scan` (every point), the limb as in `previous_pose` ((J-1)
// x 3, the previous frame's body pose), then each joint as in `previous_pose` and turned by each
// of its angles, top down, restarts.passes times, keeping each candidate that lowers the
// restart_score against `sample`; no fit. `landed`: the fit to restart (its body pose (J-1) x 3).
// Throws what model::evaluate throws.
LimbSearch search_limb_starts(const model::BodyModel& model, const model::Params& landed,
                              const Eigen::MatrixX3d& previous_pose, const ScanIndex& scan, const ScanIndex& sample,
                              const LimbRestarts& restarts,
                              model::PoseCorrectives correctives = model::PoseCorrectives::Auto);

}  // namespace varen::registration

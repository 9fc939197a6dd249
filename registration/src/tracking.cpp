#include "varen/registration/tracking.h"

#include <utility>

#include "varen/model/error.h"
#include "varen/model/joint_dependencies.h"
#include "varen/model/stopwatch.h"
#include "varen/registration/limb_restarts.h"
#include "varen/registration/rigid_alignment.h"

#include "fit_stages.h"

namespace varen::registration {

namespace {

// A tracking fit from `start` with the pose prior pulling towards `prior_pose` ((J-1) x 3).
FitResult fit_from(const model::BodyModel& model, const model::PointCloud& scan, const ScanIndex& index,
                   const Landmarks& landmarks, model::Params start, Eigen::MatrixX3d prior_pose,
                   const Schedule& schedule, const FitOptions& options, const model::Stopwatch& started) {
  if (start.body_pose.rows() != model.num_joints() - 1)
    start.body_pose = Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3);
  if (prior_pose.rows() != model.num_joints() - 1) prior_pose = start.body_pose;
  const FitContext fit{model,
                       scan,
                       index,
                       landmarks,
                       schedule,
                       options,
                       std::move(prior_pose),
                       true,
                       model::vertex_joint_dependencies(model, options.correctives)};
  return run_stages(fit, start, started);
}

// `result` fitted again, the prior still pulling towards `previous`, from the start the search
// down its far limbs finds (limb_restarts.h), and replaced when that fit explains the scan better.
FitResult restart_limbs(const model::BodyModel& model, const model::PointCloud& scan, const ScanIndex& index,
                        const Landmarks& landmarks, const model::Params& previous, FitResult result,
                        const Schedule& schedule, const FitOptions& options) {
  const LimbRestarts& restarts = schedule.limb_restarts;
  if (restarts.trigger <= 0.0 || restarts.limbs.empty()) return result;
  const ScanIndex sample(strided_points(scan.points, restarts.scan_samples), Eigen::MatrixX3d());
  const LimbSearch search =
      search_limb_starts(model, result.params, previous.body_pose, index, sample, restarts, options.correctives);
  result.restarted_limbs = search.limbs;
  if (search.start_score >= search.landed_score) return result;
  FitResult restarted =
      fit_from(model, scan, index, landmarks, search.start, previous.body_pose, schedule, options, model::Stopwatch());
  if (restart_score(model, restarted.params, sample, restarts.cap, options.correctives) >= search.landed_score)
    return result;
  restarted.restarted_limbs = search.limbs;
  restarted.restart_kept = true;
  return restarted;
}

}  // namespace

FitResult track_frame(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                      const model::Params& previous, const Schedule& schedule, const FitOptions& options) {
  const model::Stopwatch started;
  if (scan.empty()) throw Error("track: the scan has no points");
  check_landmarks(model, landmarks);
  const ScanIndex index(scan.points, scan.has_normals() ? scan.normals : Eigen::MatrixX3d());
  return fit_from(model, scan, index, landmarks, previous, previous.body_pose, schedule, options, started);
}

FitResult SequenceFrame::fit(const model::PointCloud& scan, const Landmarks& landmarks) const {
  const model::Stopwatch started;
  if (scan.empty()) throw Error("track: the scan has no points");
  check_landmarks(model_, landmarks);
  // One index of the scan for the fit, its slip rescue and its limb restarts.
  const ScanIndex index(scan.points, scan.has_normals() ? scan.normals : Eigen::MatrixX3d());
  const model::Params start = placed_rigidly_ ? place_rigidly(model_, start_, scan, landmarks) : start_;
  FitResult result = fit_from(model_, scan, index, landmarks, start, start.body_pose, schedule_, options_, started);
  const bool check = options_.compute_metrics && options_.slip_scan_to_mesh_mm > 0.0;
  if (check && result.metrics.scan_to_mesh.median > options_.slip_scan_to_mesh_mm) {
    const model::Params placed = place_rigidly(model_, start_, scan, landmarks);
    FitResult rescue =
        fit_from(model_, scan, index, landmarks, placed, placed.body_pose, schedule_, options_, model::Stopwatch());
    if (rescue.metrics.scan_to_mesh.median < result.metrics.scan_to_mesh.median) result = std::move(rescue);
  }
  result = restart_limbs(model_, scan, index, landmarks, start, std::move(result), schedule_, options_);
  result.seconds = started.seconds();
  return result;
}

void track_sequence(const model::BodyModel& model, std::size_t frame_count, const model::Params& prototype,
                    const Schedule& schedule, const FitOptions& options, const SequenceVisitor& visit) {
  model::Params start = prototype;
  bool tracked_any = false;
  for (std::size_t i = 0; i < frame_count; ++i) {
    std::optional<model::Params> next = visit(SequenceFrame(model, start, !tracked_any, i, schedule, options));
    if (!next) continue;
    start = std::move(*next);
    tracked_any = true;
  }
}

}  // namespace varen::registration

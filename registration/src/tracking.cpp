#include "varen/registration/tracking.h"

#include <utility>

#include "varen/model/error.h"
#include "varen/model/joint_dependencies.h"
#include "varen/model/stopwatch.h"
#include "varen/registration/rigid_alignment.h"

#include "fit_stages.h"

namespace varen::registration {

FitResult track_frame(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                      const model::Params& previous, const Schedule& schedule, const FitOptions& options) {
  const model::Stopwatch started;
  if (scan.empty()) throw Error("track: the scan has no points");
  check_landmarks(model, landmarks);
  const ScanIndex index(scan.points, scan.has_normals() ? scan.normals : Eigen::MatrixX3d());
  model::Params start = previous;
  if (start.body_pose.rows() != model.num_joints() - 1)
    start.body_pose = Eigen::MatrixX3d::Zero(model.num_joints() - 1, 3);
  const FitContext fit{model,           scan,     index,
                       landmarks,       schedule, options,
                       start.body_pose, true,     model::vertex_joint_dependencies(model, options.correctives)};
  return run_stages(fit, start, started);
}

FitResult SequenceFrame::fit(const model::PointCloud& scan, const Landmarks& landmarks) const {
  const model::Stopwatch started;
  if (scan.empty()) throw Error("track: the scan has no points");
  check_landmarks(model_, landmarks);
  FitResult result =
      track_frame(model_, scan, landmarks, placed_rigidly_ ? place_rigidly(model_, start_, scan, landmarks) : start_,
                  schedule_, options_);
  const bool check = options_.compute_metrics && options_.slip_scan_to_mesh_mm > 0.0;
  if (check && result.metrics.scan_to_mesh.median > options_.slip_scan_to_mesh_mm) {
    FitResult rescue =
        track_frame(model_, scan, landmarks, place_rigidly(model_, start_, scan, landmarks), schedule_, options_);
    if (rescue.metrics.scan_to_mesh.median < result.metrics.scan_to_mesh.median) result = std::move(rescue);
  }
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

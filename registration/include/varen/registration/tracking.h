#pragma once
// Tracking (paper section 3.2): the model through a sequence of scans with the prototype's shape
// fixed. track_sequence is the one loop over a sequence's frames; what a caller does with each
// frame (read it, write its outputs, refine it, record a failure) is its visitor.
// Units: metres and radians, in the scan's frame.

#include <cstddef>
#include <functional>
#include <optional>

#include "varen/model/body_model.h"
#include "varen/model/point_cloud.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/model_fit.h"
#include "varen/registration/schedule.h"

namespace varen::registration {

// One tracking fit: starts from `previous`, keeps its betas, and the pose prior pulls towards
// previous.body_pose. `landmarks` may be empty. No rigid placement, no slip check, no limb restarts. Throws
// varen::Error when the scan is empty or a landmark name is not one of the model's.
FitResult track_frame(const model::BodyModel& model, const model::PointCloud& scan, const Landmarks& landmarks,
                      const model::Params& previous, const Schedule& schedule, const FitOptions& options = {});

class SequenceFrame;

// What a caller does with one frame, typically: read its scan, call frame.fit, write the result.
// Returns the params the next frame starts from (the fit's, or ones the caller already trusts,
// such as the frame's outputs of an earlier run, without fitting), or nullopt when the frame
// failed, so the next one starts from the last tracked frame again. An exception ends the loop.
using SequenceVisitor = std::function<std::optional<model::Params>(const SequenceFrame& frame)>;

// A frame of a sequence as track_sequence hands it to its visitor: where its fit starts, and the fit.
class SequenceFrame {
 public:
  // Position in the sequence, from 0.
  std::size_t index() const { return index_; }
  // True when no tracked frame precedes this one (the first frame, or every earlier one failed):
  // fit() then places the start rigidly first, because a sequence need not put the animal where
  // its prototype scan did.
  bool placed_rigidly() const { return placed_rigidly_; }
  // The params fit() starts from: the last tracked frame's, or the prototype's before any. A
  // caller that keeps a frame's earlier outputs compares it with the start they were fitted from.
  const model::Params& start() const { return start_; }
  // Fits `scan` with track_frame from the last tracked frame's params (the prototype's before
  // any), placed rigidly first when placed_rigidly() (place_rigidly: the landmarks when >= 3, else
  // a rigid search that includes the start's own placement). When the fit slipped
  // (FitOptions::slip_scan_to_mesh_mm) the frame is fitted again from place_rigidly(start) and
  // the result with the lower scan-to-mesh median kept. Then a leg that landed away from the scan
  // is searched for again and the frame refitted from there (Schedule::limb_restarts,
  // limb_restarts.h). FitResult::seconds covers it all.
  // `landmarks` may be empty. Throws like track_frame.
  FitResult fit(const model::PointCloud& scan, const Landmarks& landmarks) const;

 private:
  friend void track_sequence(const model::BodyModel&, std::size_t, const model::Params&, const Schedule&,
                             const FitOptions&, const SequenceVisitor&);
  SequenceFrame(const model::BodyModel& model, const model::Params& start, bool placed_rigidly, std::size_t index,
                const Schedule& schedule, const FitOptions& options)
      : model_(model),
        start_(start),
        placed_rigidly_(placed_rigidly),
        index_(index),
        schedule_(schedule),
        options_(options) {}

  const model::BodyModel& model_;
  const model::Params& start_;
  bool placed_rigidly_;
  std::size_t index_;
  const Schedule& schedule_;
  const FitOptions& options_;
};

// Visits frames 0 .. frame_count-1 in order with the shape of `prototype` fixed: frame t starts
// from the last tracked frame before it, and while there is none from `prototype`, placed rigidly
// (SequenceFrame::fit). Throws what `visit` throws.
void track_sequence(const model::BodyModel& model, std::size_t frame_count, const model::Params& prototype,
                    const Schedule& schedule, const FitOptions& options, const SequenceVisitor& visit);

}  // namespace varen::registration

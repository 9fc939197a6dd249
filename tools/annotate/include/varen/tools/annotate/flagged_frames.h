#pragma once
// The frames of one sequence of a `varen register` output that need a person's landmarks: those
// that failed, carry a quality flag (missing part, far from the mesh, fit misses the scan, too few
// points) or slipped (their fit's median scan-to-mesh distance is still above the tracker's slip
// threshold), read from each frame's metrics.json (docs/FORMATS.md, "Batch outputs").

#include <string>
#include <vector>

#include "varen/tools/annotate/annotation_session.h"

namespace varen::tools {

struct FlaggedFrames {
  // One item per flagged frame, in frame order: the raw scan of the dataset, the run's model.ply
  // of the frame (when written), the sequence's landmarks.json in the dataset, the reasons as note.
  std::vector<AnnotationItem> items;
  int frames = 0;  // Frame folders read, flagged or not.
  // The command that re-runs the frames once their landmarks are saved: the run's own command line
  // from summary.json with --resume (whose "landmarks changed" recomputes exactly those frames and
  // the frames tracked after them), shell-quoted.
  std::string resume_command;
};

// Reads `run_sequence_dir` (OUT/<horse>/sequences/<seq>). A frame slipped when its
// fit.scan_to_mesh_mm.median exceeds `slip_median_mm` (mm). Throws varen::Error naming the file and
// key when the folder is not a sequence of a run's output, a frame's metrics.json cannot be read,
// or a flagged frame's raw scan cannot be found from metrics.json's inputs.dataset_path.
FlaggedFrames read_flagged_frames(const std::string& run_sequence_dir, double slip_median_mm);

}  // namespace varen::tools

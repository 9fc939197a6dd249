#pragma once
// A dataset of foreign horses (foreign_horse.h) in the batch layout `varen register` reads, with
// the ground truth in the horses' own topology kept apart (docs/FORMATS.md, "Foreign horses"):
//
//   OUT/<horse>/prototype/scan.ply, scan.landmarks.json   near-rest stance, the model's landmark names
//   OUT/<horse>/sequences/<gait>/frame_NNNNNN.ply, landmarks.json (~1% of the frames, at least one)
//   OUT/ground-truth/dataset.json                          generator "foreign", seed, per-horse anatomy
//   OUT/ground-truth/<horse>/horse.json, rest.mesh.ply     skeleton, landmark vertices, rest skin
//   OUT/ground-truth/<horse>/{prototype/scan, sequences/<gait>/frame_NNNNNN}.{mesh.ply,
//       landmarks.json, pose.json, labels.npy, horse_faces.npy, capture.json}
//
// Scans come from the capture simulator (floor, handler, lead rope, holes, noise). Everything
// follows from `seed`; the same options give the same bytes.

#include <cstdint>
#include <string>
#include <vector>

#include "varen/model/io/units.h"
#include "varen/tools/foreign/gait.h"
#include "varen/tools/foreign/horse.h"
#include "varen/tools/simulator/capture_layout.h"

namespace varen::tools {

struct ForeignDatasetOptions {
  int horses = 2;
  // Frames per sequence and sequences per horse; sequence k of horse h plays
  // gaits[(h * sequences_per_horse + k) % gaits.size()].
  int frames = 8;
  int sequences_per_horse = 1;
  // Gait names of the library; empty means all of them, in name order.
  std::vector<std::string> gaits;
  // The default model's landmark names to annotate (every one must be a foreign landmark).
  std::vector<std::string> landmark_names;
  double landmark_frame_fraction = 0.01;
  // RMS 3-D error of an annotated landmark (metres).
  double landmark_noise = 0.005;
  // The prototype's stance: every bone turned about every axis uniformly in +-this (degrees).
  double prototype_pose_degrees = 3.0;
  // A fixed per-sequence perturbation added to the gait (degrees, per bone and axis).
  double sequence_pose_jitter_degrees = 1.0;
  double max_heading_degrees = 20.0;  // Heading uniform in +-this, facing either way.
  double max_placement = 0.3;         // Footprint centre uniform in +-this around the volume's (metres).
  model::Units units = model::Units::Metres;
  ForeignHorseOptions horse;
  CaptureOptions capture;
  std::uint64_t seed = 0;
};

struct ForeignDatasetSummary {
  int horses = 0;
  int sequences = 0;
  int frames = 0;  // Sequence frames (prototypes not counted).
  long long points = 0;
  int landmark_frames = 0;
};

// Writes the dataset under `out_dir`. Throws varen::Error (one line naming the option) when
// `horses` or `frames` is not positive, a gait is not in `gaits` or names a bone the skeleton
// lacks, a landmark name is not one foreign_landmark_names() knows, or a file cannot be written.
ForeignDatasetSummary generate_foreign_dataset(const ForeignGaitLibrary& gaits, const std::string& out_dir,
                                               const ForeignDatasetOptions& options);

}  // namespace varen::tools

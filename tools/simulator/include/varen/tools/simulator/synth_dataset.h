#pragma once
// A simulated dataset in the batch layout, with its ground truth kept apart:
//
//   OUT/<horse>/prototype/scan.ply                    near-neutral pose, all pods
//   OUT/<horse>/prototype/scan.landmarks.json         the model's landmarks + annotation noise
//   OUT/<horse>/sequences/<motion>/frame_NNNNNN.ply
//   OUT/<horse>/sequences/<motion>/landmarks.json     ~1% of the frames (at least one)
//   OUT/ground-truth/dataset.json                     options, seed, model, per-horse betas
//   OUT/ground-truth/<horse>/offsets.npy              float64 (V,): the horse's offset field (metres)
//   OUT/ground-truth/<horse>/{prototype/scan, sequences/<motion>/frame_NNNNNN}.{params.json,
//       mesh.ply, labels.npy, horse_faces.npy, capture.json, landmarks.json}
//
// Each horse has betas ~ N(0, 1) and its own smooth offset field; each sequence its own placement
// (floor tilt, heading, position), handler and holes. Everything follows from `seed`.

#include <cstdint>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/io/units.h"
#include "varen/tools/simulator/capture_layout.h"
#include "varen/tools/simulator/motions.h"
#include "varen/tools/simulator/offset_field.h"

namespace varen::tools {

struct SynthDatasetOptions {
  int horses = 2;
  // Frames per sequence, and sequences per horse; sequence k of horse h plays
  // motions[(h * sequences_per_horse + k) % motions.size()].
  int frames = 8;
  int sequences_per_horse = 1;
  // Motion names of the library; empty means all of them, in name order.
  std::vector<std::string> motions;
  // Share of sequence frames that get landmarks (at least one frame per sequence).
  double landmark_frame_fraction = 0.01;
  // RMS 3-D error of an annotated landmark (metres): an isotropic Gaussian per axis of sigma / sqrt(3).
  double landmark_noise = 0.005;
  OffsetFieldOptions offsets;
  // The prototype's pose: every body_pose component uniform in +-this (degrees).
  double prototype_pose_degrees = 3.0;
  // A fixed per-sequence perturbation added to the motion's pose (degrees, per component).
  double sequence_pose_jitter_degrees = 1.0;
  // Heading: uniform in +-this about the volume's long axis, facing either way (degrees).
  double max_heading_degrees = 20.0;
  // Horizontal placement: uniform in +-this around the volume's centre (metres).
  double max_placement = 0.3;
  // Units of the written scans (Metres or Millimetres); ground truth is always metres.
  model::Units units = model::Units::Metres;
  // Rig, floor, handler, noise and holes of every capture; `seed` and the floor normal are set per sequence.
  CaptureOptions capture;
  std::uint64_t seed = 0;
};

struct SynthDatasetSummary {
  int horses = 0;
  int sequences = 0;
  int frames = 0;           // Sequence frames (prototypes not counted).
  long long points = 0;     // Over all scans.
  int landmark_frames = 0;  // Sequence frames with landmarks.
};

// Writes the dataset under `out_dir`. Throws varen::Error when the model has no landmarks, a
// motion is not in `motions` or names a joint the model lacks, counts are not positive, or a file
// cannot be written.
SynthDatasetSummary generate_synth_dataset(const model::BodyModel& model, const MotionLibrary& motions,
                                           const std::string& out_dir, const SynthDatasetOptions& options);

}  // namespace varen::tools

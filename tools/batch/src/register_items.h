#pragma once
// The two kinds of work of a batch run (batch_register.cpp schedules them): one prototype and
// one sequence. Each records its own failures and never throws for a bad input.

#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "varen/cleaning/box_postclean.h"
#include "varen/cleaning/clean_scan.h"
#include "varen/model/body_model.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/model_fit.h"
#include "varen/registration/refine.h"
#include "varen/tools/batch/alignment_export.h"
#include "varen/tools/batch/item_files.h"
#include "varen/tools/batch/register_dataset.h"

namespace varen::tools {

// The options of the steps of every item: the run config's, with the threads of one job.
struct StepOptions {
  cleaning::CleanOptions clean;
  registration::FitOptions fit;  // Of the prototypes and the tracked frames.
  registration::RefineOptions refine;          // Of the tracked frames.
  registration::RefineOptions personal_shape;  // Of the prototypes, when the config has a personal shape.
  cleaning::PostcleanOptions postclean;
};

// The one place a batch run sets its steps' thread counts.
StepOptions step_options(const RegisterConfig& config, int threads_per_job);

struct BatchContext {
  const model::BodyModel& model;
  const RegisterConfig& config;
  const BatchOptions& options;
  std::string out_dir;
  std::string dataset_root;  // DatasetLayout::root: the items' dataset_path (item_inputs.h) is relative to it.
  RunFingerprint fingerprint;
  StepOptions steps;
  ProgressReporter& progress;
};

// Wall and process CPU seconds per phase of the items a run computed (resumed ones cost
// nothing), summed: the keys of an item's metrics.json "timings" and "cpu_timings" ("read",
// "clean", "fit", "refine", "postclean", "write", "total").
struct PhaseTimes {
  int items = 0;
  std::map<std::string, double> seconds, cpu_seconds;
  // Adds one item's metrics.json (its "timings" and "cpu_timings").
  void add(const nlohmann::json& metrics);
  void add(const PhaseTimes& other);
  // The inverse of to_json (its "items", "seconds" and "cpu_seconds").
  static PhaseTimes from_json(const nlohmann::json& phases);
  // {"items", "seconds", "seconds_per_item", "cpu_seconds", "cpu_seconds_per_item"}, each
  // {phase: value}.
  nlohmann::json to_json() const;
};

struct PrototypeOutcome {
  bool ok = false;
  bool resumed = false;
  model::Params params;
  // V x 3 rest-pose displacements (model/personal_shape.h) when the run has a personal shape.
  std::optional<Eigen::MatrixX3d> personal_shape;
  // The prototype's annotations (empty without a landmark file): where its frames' landmarks
  // are placed on a personal shape (registration/landmark_placement.h).
  registration::Landmarks landmarks;
  std::string reason;
  bool busy = false;  // PrototypeTurn::IfFree found another process at it; nothing else is set.
  // prototype_crc32 (item_inputs.h) of its folder when ok: what its frames are tracked from.
  std::string fingerprint;
  // Why --resume recomputed its earlier outputs (read_reusable_item_outputs); empty when it kept
  // them, found none or the run does not resume.
  std::string recomputed;
  PhaseTimes times;
};

// When a run takes a prototype that shards of one run share (run_lock.h's prototype lock):
// IfFree gives up at once when another process holds it (PrototypeOutcome::busy), so the run can
// fit its other prototypes first; AfterOthers waits for the holder and reads back what it wrote
// (when valid, with or without --resume).
enum class PrototypeTurn { IfFree, AfterOthers };

PrototypeOutcome run_prototype(const BatchContext& context, const DatasetHorse& horse, PrototypeTurn turn);

struct SequenceOutcome {
  int frames_ok = 0, frames_failed = 0, frames_resumed = 0, frames_exported = 0;
  int frames_withheld = 0;                      // Ok frames left out of alignments.npz.
  std::map<std::string, int> withheld_by_flag;  // Frames withheld for each flag (a frame may count for several).
  std::vector<BatchFailure> failures;
  std::vector<BatchRecomputed> recomputed;  // Frames whose earlier outputs --resume did not keep.
  PhaseTimes times;  // Of the frames computed.
};

// Tracks the frames of `sequence` in order from `prototype` (which must be ok) and writes the
// sequence's summary.csv and alignments.npz. A failed prototype fails every frame with its reason.
SequenceOutcome run_sequence(const BatchContext& context, const DatasetSequence& sequence,
                             const PrototypeOutcome& prototype);

}  // namespace varen::tools

#pragma once
// Batch registration of a whole dataset: per horse, clean and fit the prototype (shape
// and pose, landmarks from <scan>.landmarks.json); per sequence, clean and track every frame in
// order with the prototype's shape. Sequences run in parallel; frames of one sequence in order.
//
// Outputs under `out_dir` (docs/FORMATS.md "Batch outputs"):
//   <horse>/prototype/{params.json, model.ply, scan.ply, cleaned.ply, metrics.json}   item_files.h
//   <horse>/sequences/<seq>/<frame>/{params.json, model.ply, refined.ply, scan.ply, cleaned.ply, metrics.json}
//   <horse>/sequences/<seq>/{summary.csv, alignments.npz}                        alignment_export.h
//   summary.json (summary-shard-<i>-of-<N>.json for a shard of N > 1)
//
// A bad frame (unreadable, empty after cleaning, a diverged fit) is recorded with its reason and
// the run goes on. Every file is written to a temporary name and renamed, so a killed run leaves
// only complete files; with `resume`, items whose outputs are complete and valid (same model and
// config fingerprints, same own inputs: item_inputs.h) are read back instead of recomputed, which
// gives the same params as an uninterrupted run at the same thread count (the fits are
// deterministic); summary.json lists the others found with the reason.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/io/units.h"
#include "varen/tools/batch/dataset_layout.h"
#include "varen/tools/batch/dataset_shard.h"
#include "varen/tools/batch/progress.h"
#include "varen/tools/batch/register_config.h"

namespace varen::tools {

struct BatchOptions {
  // Worker threads in total; <= 0: every core. Each of the `jobs` concurrent sequences (or
  // prototypes) gets max(1, threads / jobs) for its cleaning and its Ceres solves.
  int threads = 0;
  // Sequences registered at the same time. More jobs than cores only adds memory: use it when
  // one sequence cannot keep the cores busy (short frames, many sequences).
  int jobs = 1;
  // The part of the dataset this run does (dataset_shard.h); prototypes are fitted for the
  // horses of the shard's sequences only (or read back from `out_dir` when valid).
  Shard shard;
  // Read back complete and valid outputs of an earlier run instead of recomputing them.
  bool resume = false;
  // Units of the scans: Auto decides per file (millimetres when the extent exceeds 20 units).
  model::Units units = model::Units::Auto;
  // The file (or official folder) `model` was loaded from: its CRC-32 goes into every output's
  // fingerprint and summary.json. Required.
  std::string model_path;
  // What else made `model` from that file (the --low-res-vertices, --model-axes and
  // --landmark-definitions flags and the definitions file's bytes); folded into the model's
  // fingerprint when not empty, so a resumed run with other flags recomputes.
  std::string model_preparation;
  // Written into summary.json to say how the run was started.
  std::vector<std::string> command_line;
};

struct BatchFailure {
  std::string item;  // "horse/prototype", "horse/seq/frame" or "horse/seq".
  std::string reason;
};

// An item whose earlier outputs --resume found but did not keep (item_files.h
// read_reusable_item_outputs names the reasons); items without earlier outputs are not listed.
struct BatchRecomputed {
  std::string item;  // Named as in BatchFailure.
  std::string reason;
};

struct BatchSummary {
  int horses = 0;     // Horses whose prototype the run needed.
  int sequences = 0;  // Sequences of the shard.
  int frames = 0;     // Frames of the shard's sequences.
  int frames_ok = 0;  // Registered now or read back.
  int frames_failed = 0;
  int frames_resumed = 0;                       // Of frames_ok: read back from an earlier run.
  int frames_exported = 0;                      // In an alignments.npz.
  int frames_withheld = 0;                      // Ok frames left out of the export (RegisterConfig::screening).
  std::map<std::string, int> withheld_by_flag;  // Withheld frames per flag (a frame may count for several).
  int prototypes_ok = 0;
  int prototypes_failed = 0;
  // Per horse of the run: "fitted" (by this run), "reused" (valid outputs of an earlier run or of
  // another shard) or "failed".
  std::map<std::string, std::string> prototypes;
  std::vector<BatchFailure> failures;
  std::vector<BatchRecomputed> recomputed;
  std::vector<std::string> notes;  // Ignored dataset entries.
  double seconds = 0.0;
  std::string summary_path;  // The summary JSON written.
  bool any_failure() const { return frames_failed > 0 || prototypes_failed > 0; }
};

// What a run over `layout` does for `shard`: the horses whose prototype it needs (every horse
// without sharding, else those of the shard's sequences, plus the horses without sequences whose
// position among those is congruent to the shard's index) and the shard's sequences.
struct BatchPlan {
  std::vector<const DatasetHorse*> horses;
  std::vector<const DatasetSequence*> sequences;
  // Units of work a progress reporter counts: one per prototype and one per frame.
  int work_items() const;
};
BatchPlan plan_batch(const DatasetLayout& layout, const Shard& shard);

// Runs the batch, holding the run lock of `options.shard` on `out_dir` (run_lock.h). Throws
// varen::Error only for problems of the whole run (an output folder that cannot be written or that
// another live run holds, a dataset with no horse); problems of one item become failures.
BatchSummary register_dataset(const model::BodyModel& model, const DatasetLayout& layout, const std::string& out_dir,
                              const RegisterConfig& config, const BatchOptions& options, ProgressReporter& progress);

// The summary file name of a run: summary.json, or summary-shard-<i>-of-<N>.json.
std::string summary_file_name(const Shard& shard);

}  // namespace varen::tools

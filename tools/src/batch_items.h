#pragma once
// The two kinds of work of a batch run (batch_register.cpp schedules them): one prototype and
// one sequence. Each records its own failures and never throws for a bad input.

#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/tools/alignment_export.h"
#include "varen/tools/batch_register.h"
#include "varen/tools/frame_outputs.h"

namespace varen::tools {

struct BatchContext {
  const model::BodyModel& model;
  const RegisterConfig& config;
  const BatchOptions& options;
  std::string out_dir;
  RunFingerprint fingerprint;
  int threads_per_job = 1;
  ProgressReporter& progress;
};

struct PrototypeOutcome {
  bool ok = false;
  bool resumed = false;
  model::Params params;
  std::string reason;
};

PrototypeOutcome run_prototype(const BatchContext& context, const DatasetHorse& horse);

struct SequenceOutcome {
  int frames_ok = 0, frames_failed = 0, frames_resumed = 0, frames_exported = 0;
  std::vector<BatchFailure> failures;
};

// Tracks the frames of `sequence` in order from `prototype` (which must be ok) and writes the
// sequence's summary.csv and alignments.npz. A failed prototype fails every frame with its reason.
SequenceOutcome run_sequence(const BatchContext& context, const DatasetSequence& sequence,
                             const PrototypeOutcome& prototype);

}  // namespace varen::tools

#pragma once
// `varen synth dataset --foreign`: the flags of the foreign-horse dataset and its run
// (synth_foreign.cpp), kept beside synth_command.cpp's model dataset.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "varen/tools/foreign/dataset.h"
#include "varen/tools/simulator/synth_dataset.h"

namespace varen::cli {

struct ForeignFlags {
  bool enabled = false;
  std::vector<std::string> gaits;
  std::string gaits_file;
  int vertices = 8000;
};

// Adds --foreign, --gait, --gaits-file and --vertices to `command`.
void add_foreign_flags(CLI::App& command, ForeignFlags& flags);

// Writes the foreign dataset: counts, seed, units, rig and landmark options come from `base` (the
// model dataset's flags), the landmark names from the model at `model_path` (default model when
// empty). Throws varen::Error on bad flags (e.g. --motions given with --foreign).
void run_foreign_dataset(const ForeignFlags& flags, const tools::SynthDatasetOptions& base,
                         const std::string& model_path, const std::string& out, bool motions_given);

}  // namespace varen::cli

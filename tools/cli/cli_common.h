#pragma once
// Flags several commands share, parsed the same way everywhere.

#include <CLI/CLI.hpp>
#include <string>

#include "varen/model/body_model.h"
#include "varen/model/io/units.h"
#include "varen/model/parallel_for.h"

namespace varen::cli {

// `--model PATH`: a model file or the official VAREN folder; absent means the default model.
void add_model_flag(CLI::App& command, std::string& path);
// The model `--model` names (varen::model::resolve_model_path), loaded and validated. Throws
// varen::Error naming the file, or saying how to build the default model when there is none.
model::BodyModel load_model_flag(const std::string& path);

// `--threads N`: worker threads; 0 (the default) means every core. Read with resolve_threads.
void add_threads_flag(CLI::App& command, int& threads);
// `threads`, or the number of cores when it is 0.
using model::resolve_threads;

// `--units mm|m|auto` for commands that read scans; `units` keeps its value when absent. A
// bad value throws varen::Error ("--units: expected m, mm or auto, got ...") during parsing.
// `units` (like every bound variable) must outlive the parse.
void add_units_flag(CLI::App& command, model::Units& units);

}  // namespace varen::cli

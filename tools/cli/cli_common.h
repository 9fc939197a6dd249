#pragma once
// Flags several commands share, parsed the same way everywhere.

#include <CLI/CLI.hpp>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "varen/model/body_model.h"
#include "varen/model/error.h"
#include "varen/model/io/model_preparation.h"
#include "varen/model/io/units.h"
#include "varen/model/parallel_for.h"

namespace varen::cli {

// The flags of every command that takes a model (docs/FORMATS.md "Model conventions").
struct ModelFlags {
  std::string path;                  // --model: a model file or the official VAREN folder; empty: the default.
  int low_res_vertices = 0;          // --low-res-vertices N; 0: the file's or the known layout's prefix.
  std::string axes;                  // --model-axes x-forward,z-up; empty: declared in the file or detected.
  std::string landmark_definitions;  // --landmark-definitions L.json; empty: share/configs/landmarks.json.
};

// Adds --model (described by `model_help`, or the generic text when empty), --low-res-vertices,
// --model-axes and --landmark-definitions.
void add_model_flag(CLI::App& command, ModelFlags& flags, const std::string& model_help = "");
// The same without --model, for a command that takes the model as its argument.
void add_model_preparation_flags(CLI::App& command, ModelFlags& flags);
// The model `flags.path` names (varen::model::resolve_model_path), loaded, prepared with the other
// flags (model_preparation.h) and validated. For a command that reads landmarks
// (`uses_landmarks`), the landmark rules that did not apply are one warning line on stderr. Throws
// varen::Error naming the file, or saying how to build the default model when there is none.
model::BodyModel load_model_flag(const ModelFlags& flags, bool uses_landmarks = false);
model::PreparedModel load_prepared_model_flag(const ModelFlags& flags, bool uses_landmarks = false);

// `--threads N`: worker threads; 0 (the default) means every core. Read with resolve_threads.
void add_threads_flag(CLI::App& command, int& threads);
// `threads`, or the number of cores when it is 0.
using model::resolve_threads;

// `--units mm|m|auto` for commands that read scans; `units` keeps its value when absent. A
// bad value fails the parse ("--units: expected m, mm or auto, got ...", the usage exit code).
// `units` (like every bound variable) must outlive the parse.
void add_units_flag(CLI::App& command, model::Units& units);

// A flag value the parser took but the command cannot (--jobs 0, --view top, --shard 3/2): a
// usage error like the parser's own, so the command exits 2 as for any command line that does
// not parse (main.cpp), not 1 as for bad input files.
class UsageError : public Error {
 public:
  using Error::Error;
};

// The result of `interpret()`, a parse of flag values that throws varen::Error when they are bad,
// with that error thrown as a UsageError.
template <typename Interpret>
auto usage_checked(Interpret&& interpret) -> decltype(interpret()) {
  try {
    return interpret();
  } catch (const UsageError&) {
    throw;
  } catch (const Error& error) {
    throw UsageError(error.what());
  }
}

// The one line a command prints for a failure: "error: <what>", and for a varen::OptionError about
// an option `command` has a flag for, the flag to try: "... (try --units mm or auto)". The library
// words its errors in terms of the data; only here do they meet the flags.
std::string error_line(const CLI::App& command, const std::exception& error);

// The process's own argument list, for summary files (Linux: /proc/self/cmdline; empty elsewhere).
std::vector<std::string> own_command_line();

// Checks of numeric flags whose message says what was expected and what was given, e.g.
// "--threads: expected a whole number >= 0, got -1" (CLI11 puts the flag in front). They read the
// text as given, so a word ("abc") fails the same way as a number out of range.
// A whole number in [min, max]: for integer flags.
CLI::Validator whole_number(long long min, long long max = std::numeric_limits<long long>::max());
// A finite number >= min (> min when `exclusive`), at most max: for floating-point flags.
CLI::Validator real_number(double min, bool exclusive = false, double max = std::numeric_limits<double>::infinity());

}  // namespace varen::cli

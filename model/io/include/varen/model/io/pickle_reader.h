#pragma once
// A restricted Python pickle reader for the subset the SMPL-family model files and PyTorch
// checkpoints use (protocols 2 to 5). It is safe by construction: it never executes anything;
// the only globals it accepts are the data classes of pickle_globals.h, which it rebuilds as
// plain data, and any other global (`os.system`, `builtins.eval`, ...) is refused with an error
// naming it. Lengths are checked against the remaining input before anything is allocated,
// memo indices are checked, and the nesting depth of the result is bounded.
//
// Throws varen::Error "<source>: pickle offset N: <what>" for every malformed, truncated or
// refused input.

#include <cstddef>
#include <functional>
#include <string>

#include "varen/model/io/pickle_value.h"

namespace varen::model {

struct PickleReadOptions {
  // Deepest nesting of containers accepted (a dict of lists of arrays is depth 3). Model files
  // need less than 10; the bound keeps recursive consumers of the tree within the call stack.
  int max_depth = 64;
  // Resolves a persistent id (opcode BINPERSID), e.g. a torch storage reference. Without one,
  // persistent ids are refused.
  std::function<PickleValuePtr(const PickleValue& persistent_id)> persistent_load;
};

// Reads the pickle in `bytes`; `source` (a file name) prefixes every error message.
PickleValuePtr read_pickle(const std::string& bytes, const std::string& source, const PickleReadOptions& options = {});

// Reads the pickle file at `path`.
PickleValuePtr read_pickle_file(const std::string& path, const PickleReadOptions& options = {});

}  // namespace varen::model

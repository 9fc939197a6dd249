#pragma once
// NumPy's .npz archives: a zip of `<name>.npy` members, as np.savez / np.savez_compressed
// write them and np.load reads them.

#include <map>
#include <string>

#include "varen/model/io/ndarray.h"

namespace varen {

// Reads every `<name>.npy` member of the archive at `path`, keyed by `<name>`. Members that are
// not .npy arrays (directories, other files) are skipped. Throws varen::Error naming the file
// and the member on a missing, truncated or corrupt archive or array.
std::map<std::string, NdArray> read_npz(const std::string& path);
// Same, from archive bytes in memory; `name` is used in error messages.
std::map<std::string, NdArray> parse_npz(const std::string& bytes, const std::string& name);

// Archive bytes holding `arrays` as `<name>.npy` members in key order, deflated when
// `compress` (np.savez_compressed) or stored (np.savez). With `min_saving` > 0, a member whose
// deflated form is not at least that fraction smaller is stored (see ZipWriter::add).
// Byte-deterministic.
std::string serialize_npz(const std::map<std::string, NdArray>& arrays, bool compress = true, double min_saving = 0.0);
// Writes serialize_npz(...) to `path` atomically (nothing is left at `path` on failure).
void write_npz(const std::string& path, const std::map<std::string, NdArray>& arrays, bool compress = true,
               double min_saving = 0.0);

}  // namespace varen

#include "output_check.h"

#include <filesystem>

#include "varen/model/error.h"

namespace varen::cli {

namespace fs = std::filesystem;

namespace {

// The path with links and dot segments resolved as far as it exists; just normalised when even
// that fails (an unreadable folder), which still catches the same spelling twice.
fs::path canonical(const std::string& path) {
  std::error_code error;
  const fs::path resolved = fs::weakly_canonical(fs::absolute(path, error), error);
  return error ? fs::path(path).lexically_normal() : resolved;
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  if (fs::exists(a, error) && fs::exists(b, error)) return fs::equivalent(a, b, error);
  return canonical(a) == canonical(b);
}

void check_outputs(const std::vector<std::string>& inputs, const std::vector<OutputFile>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const OutputFile& output = outputs[i];
    if (output.path.empty()) continue;
    for (const std::string& input : inputs)
      if (!input.empty() && same_file(output.path, input))
        throw file_error(output.path, "would overwrite the input " + input);
    for (std::size_t j = 0; j < i; ++j) {
      const OutputFile& earlier = outputs[j];
      if (earlier.path.empty() || !same_file(output.path, earlier.path)) continue;
      if (!output.from.empty() && !earlier.from.empty() && output.from != earlier.from)
        throw file_error(output.path, "would be written twice, for " + earlier.from + " and " + output.from);
      throw file_error(output.path, "would be written twice" +
                                        (earlier.path == output.path ? "" : " (also as " + earlier.path + ")"));
    }
  }
}

void check_output_folder(const std::string& input, const std::string& out) {
  const fs::path folder = canonical(input), inside = canonical(out);
  for (fs::path at = inside; !at.empty(); at = at.parent_path()) {
    if (at == folder || same_file(at.string(), input))
      throw file_error(out, at == inside ? "the output folder is the input folder " + input
                                         : "the output folder would be inside the input folder " + input);
    if (at == at.parent_path()) break;
  }
}

}  // namespace varen::cli

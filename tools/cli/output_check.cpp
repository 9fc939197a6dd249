#include "output_check.h"

#include <sys/stat.h>

#include <filesystem>
#include <map>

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

// What names one file however it is spelt: the device and inode of an existing file (so links
// and hard links match), else the canonical path (an output not written yet).
std::string file_key(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0)
    return "inode " + std::to_string(info.st_dev) + ":" + std::to_string(info.st_ino);
  return canonical(path).string();
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  if (fs::exists(a, error) && fs::exists(b, error)) return fs::equivalent(a, b, error);
  return canonical(a) == canonical(b);
}

void check_outputs(const std::vector<std::string>& inputs, const std::vector<OutputFile>& outputs) {
  // One key per path, looked up in maps: a sequence of thousands of frames would otherwise compare
  // every pair of its outputs through the file system.
  std::map<std::string, const std::string*> input_of;
  for (const std::string& input : inputs)
    if (!input.empty()) input_of.emplace(file_key(input), &input);
  std::map<std::string, const OutputFile*> output_of;
  for (const OutputFile& output : outputs) {
    if (output.path.empty()) continue;
    const std::string key = file_key(output.path);
    if (const auto input = input_of.find(key); input != input_of.end())
      throw file_error(output.path, "would overwrite the input " + *input->second);
    const auto [found, inserted] = output_of.emplace(key, &output);
    if (inserted) continue;
    const OutputFile& earlier = *found->second;
    if (!output.from.empty() && !earlier.from.empty() && output.from != earlier.from)
      throw file_error(output.path, "would be written twice, for " + earlier.from + " and " + output.from);
    throw file_error(output.path, "would be written twice" +
                                      (earlier.path == output.path ? "" : " (also as " + earlier.path + ")"));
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

void check_input_outside_output_folder(const std::string& input, const std::string& out) {
  const fs::path folder = canonical(out);
  for (fs::path at = canonical(input); !at.empty(); at = at.parent_path()) {
    if (at == folder || same_file(at.string(), out))
      throw file_error(out, "would replace the folder holding the input " + input);
    if (at == at.parent_path()) break;
  }
}

}  // namespace varen::cli

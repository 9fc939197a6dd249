#include "varen/model/io/model_files.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "varen/model/error.h"
#include "varen/model/io/file_extension.h"
#include "varen/model/io/model_npz.h"
#include "varen/model/io/official_model.h"
#include "varen/model/option_error.h"

namespace varen::model {
namespace {

namespace fs = std::filesystem;

const char kDefaultModelRelative[] = "share/models/horse-default/model.npz";

// One entry per model file kind; load_model takes the first whose `accepts` is true.
struct ModelReader {
  std::function<bool(const std::string& path)> accepts;
  std::function<BodyModel(const std::string& path)> read;
};

const std::vector<ModelReader>& model_readers() {
  static const std::vector<ModelReader> readers = {
      {[](const std::string& path) { return lower_extension(path) == ".npz"; }, load_model_npz},
      {[](const std::string& path) { return lower_extension(path) == ".pkl"; }, load_smpl_pickle},
      {[](const std::string& path) { return fs::is_directory(path); }, load_varen_download},
  };
  return readers;
}

}  // namespace

PreparedModel load_prepared_model(const std::string& path, const ModelPreparationOptions& options) {
  for (const ModelReader& reader : model_readers())
    if (reader.accepts(path)) return prepare_model(reader.read(path), path, options);
  throw Error("unsupported model path " + path +
              ", expected a .npz archive, an SMPL-family .pkl or a VAREN download folder");
}

BodyModel load_model(const std::string& path) { return load_prepared_model(path, {}).model; }

std::string find_in_parents(const std::string& start, const std::string& relative) {
  if (start.empty()) return "";
  std::error_code error;
  fs::path directory = fs::absolute(start, error);
  if (error) return "";
  while (true) {
    const fs::path candidate = directory / relative;
    if (fs::exists(candidate, error)) return candidate.string();
    if (directory == directory.parent_path() || directory.empty()) return "";
    directory = directory.parent_path();
  }
}

std::string default_model_path() {
  if (const char* configured = std::getenv("VAREN_MODEL"); configured != nullptr && *configured != '\0')
    return configured;

  std::error_code error;
  const fs::path executable = fs::read_symlink("/proc/self/exe", error);
  const std::string executable_directory = error ? std::string() : executable.parent_path().string();
  if (std::string found = find_in_parents(executable_directory, kDefaultModelRelative); !found.empty()) return found;

  const fs::path built = fs::path(VAREN_BINARY_DIR) / kDefaultModelRelative;
  if (fs::exists(built, error)) return built.string();

  throw OptionError(
      Error("no default model: " + std::string(kDefaultModelRelative) + " was found neither above " +
            (executable_directory.empty() ? std::string("the executable") : executable_directory) + " nor in " +
            VAREN_BINARY_DIR + "; run tools/setup.sh to build it, or set VAREN_MODEL to a model file"),
      "model", "PATH");
}

std::string resolve_model_path(const std::string& path) { return path.empty() ? default_model_path() : path; }

}  // namespace varen::model

#include "cli_common.h"

#include <algorithm>

#include "varen/model/io/model_files.h"

namespace varen::cli {

void add_model_flag(CLI::App& command, std::string& path) {
  command.add_option(
      "--model", path,
      "Model file (.npz, .pkl) or the official VAREN folder; default: $VAREN_MODEL, else the default horse model");
}

model::BodyModel load_model_flag(const std::string& path) { return model::load_model(model::resolve_model_path(path)); }

void add_threads_flag(CLI::App& command, int& threads) {
  command.add_option("--threads", threads, "Worker threads (0: every core)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

void add_units_flag(CLI::App& command, model::Units& units) {
  command
      .add_option_function<std::string>(
          "--units", [&units](const std::string& text) { units = model::parse_units(text, "--units"); },
          "Units of the scan files: m, mm or auto (auto: millimetres when the bounding-box diagonal exceeds 20)")
      ->default_str(model::units_name(units));
}

}  // namespace varen::cli

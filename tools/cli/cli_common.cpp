#include "cli_common.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include "varen/model/error.h"
#include "varen/model/io/model_files.h"
#include "varen/model/model_frame.h"
#include "varen/model/option_error.h"

namespace varen::cli {
namespace {

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

// " (try --units mm or auto)" when `command` has a flag for the option the error is about
// ("points" -> --points), else nothing.
std::string flag_hint(const CLI::App& command, const OptionError& error) {
  std::string flag = "--" + error.option();
  for (char& c : flag)
    if (c == '_') c = '-';
  if (command.get_option_no_throw(flag) == nullptr) return "";
  return error.suggestion().empty() ? " (" + flag + ")" : " (try " + flag + " " + error.suggestion() + ")";
}

}  // namespace

std::string error_line(const CLI::App& command, const std::exception& error) {
  const auto* option_error = dynamic_cast<const OptionError*>(&error);
  return std::string("error: ") + error.what() + (option_error ? flag_hint(command, *option_error) : "");
}

void add_model_flag(CLI::App& command, ModelFlags& flags, const std::string& model_help) {
  command.add_option("--model", flags.path,
                     model_help.empty() ? "Model file (.npz, .pkl) or the official VAREN folder; default: "
                                          "$VAREN_MODEL, else the default horse model"
                                        : model_help);
  add_model_preparation_flags(command, flags);
}

void add_model_preparation_flags(CLI::App& command, ModelFlags& flags) {
  command.add_option("--low-res-vertices", flags.low_res_vertices,
                     "Size of the model's low-resolution vertex prefix (default: the file's, or 3647 for VAREN)")
      ->check(whole_number(1));
  command.add_option("--model-axes", flags.axes,
                     "The model file's frame, e.g. x-forward,z-up (default: declared in the file, or detected from "
                     "the skeleton)");
  command.add_option("--landmark-definitions", flags.landmark_definitions,
                     "Landmark definitions JSON (e.g. from `varen model landmarks`), replacing the model's own "
                     "landmarks of the same names (default: share/configs/landmarks.json for the names it lacks)");
}

model::PreparedModel load_prepared_model_flag(const ModelFlags& flags, bool uses_landmarks) {
  model::ModelPreparationOptions options;
  options.low_res_vertices = flags.low_res_vertices;
  options.axes = usage_checked([&] {
    if (!flags.axes.empty()) model::parse_model_axes(flags.axes, "--model-axes");
    return flags.axes;
  });
  options.landmark_definitions = flags.landmark_definitions;
  model::PreparedModel prepared = model::load_prepared_model(model::resolve_model_path(flags.path), options);
  if (uses_landmarks && !prepared.skipped_landmarks.empty()) {
    std::string names;
    for (const std::string& line : prepared.skipped_landmarks) names += (names.empty() ? "" : "; ") + line;
    std::cerr << "warning: " << prepared.landmark_rules_path << ": landmark rules not applied to model '"
              << prepared.model.name << "': " << names << "\n";
  }
  return prepared;
}

model::BodyModel load_model_flag(const ModelFlags& flags, bool uses_landmarks) {
  return load_prepared_model_flag(flags, uses_landmarks).model;
}

void add_threads_flag(CLI::App& command, int& threads) {
  command.add_option("--threads", threads, "Worker threads (0: every core)")
      ->check(whole_number(0))
      ->capture_default_str();
}

void add_units_flag(CLI::App& command, model::Units& units) {
  command
      .add_option_function<std::string>(
          "--units",
          [&units](const std::string& text) {
            // A parse error of the command line, like CLI11's own: the usage exit code.
            try {
              units = model::parse_units(text, "--units");
            } catch (const Error& error) {
              throw CLI::ValidationError(error.what());
            }
          },
          "Units of the scan files: m, mm or auto (auto: millimetres when the bounding-box diagonal exceeds 20)")
      ->default_str(model::units_name(units));
}

CLI::Validator whole_number(long long min, long long max) {
  const std::string bounds = max == std::numeric_limits<long long>::max()
                                 ? ">= " + std::to_string(min)
                                 : "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long value = std::strtoll(text.c_str(), &end, 10);
        const bool whole = !text.empty() && end == text.c_str() + text.size() && errno == 0;
        if (whole && value >= min && value <= max) return "";
        return "expected a whole number " + bounds + ", got " + text;
      },
      "whole number " + bounds);
}

CLI::Validator real_number(double min, bool exclusive, double max) {
  std::string bounds = (exclusive ? "> " : ">= ") + format_number(min);
  if (std::isfinite(max)) bounds = (exclusive ? "in (" : "in [") + format_number(min) + ", " + format_number(max) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        const bool number = !text.empty() && end == text.c_str() + text.size() && std::isfinite(value);
        if (number && (exclusive ? value > min : value >= min) && value <= max) return "";
        return "expected a number " + bounds + ", got " + text;
      },
      "number " + bounds);
}

std::vector<std::string> own_command_line() {
  std::vector<std::string> arguments;
  std::ifstream file("/proc/self/cmdline", std::ios::binary);
  std::string argument;
  while (std::getline(file, argument, '\0')) arguments.push_back(argument);
  return arguments;
}

}  // namespace varen::cli

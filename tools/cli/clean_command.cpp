// `varen clean IN... --out OUT`: the cleaning pipeline of cleaning/clean_scan.h on raw frames.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/cleaning/clean_report.h"
#include "varen/cleaning/clean_scan.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/units.h"

namespace varen::cli {

namespace {

namespace fs = std::filesystem;

struct CleanFlags {
  std::vector<std::string> inputs;
  std::string out;
  model::Units units = model::Units::Auto;
  std::string report;
  std::string prior;
  std::string up;
  int points = 20000;
  int threads = 0;
  std::uint64_t seed = 0;
  bool strict = false;
};

Eigen::Vector3d parse_up(const std::string& text) {
  std::stringstream stream(text);
  std::string item;
  std::vector<double> values;
  while (std::getline(stream, item, ',')) {
    try {
      std::size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError("--up: expected three numbers x,y,z, got '" + text + "'");
    }
  }
  if (values.size() != 3) throw UsageError("--up: expected three numbers x,y,z, got '" + text + "'");
  const Eigen::Vector3d up(values[0], values[1], values[2]);
  if (!up.allFinite() || !(up.norm() > 0))
    throw UsageError("--up: expected a non-zero finite direction, got '" + text + "'");
  return up.normalized();
}

// Where the cleaned frame of `input` goes: OUT itself for one input that is not a directory,
// else OUT/<stem>.ply.
std::string output_path(const CleanFlags& flags, const std::string& input) {
  const bool into_directory =
      flags.inputs.size() > 1 || fs::is_directory(flags.out) || (!flags.out.empty() && flags.out.back() == '/');
  if (!into_directory) return flags.out;
  return (fs::path(flags.out) / (fs::path(input).stem().string() + ".ply")).string();
}

// Refuses, before any work, an output the writer cannot write or that would overwrite an input,
// the prior or another output (two inputs of one stem).
void check_clean_outputs(const CleanFlags& flags) {
  std::vector<OutputFile> outputs;
  for (const std::string& input : flags.inputs) {
    outputs.push_back({output_path(flags, input), input});
    cleaning::check_point_cloud_extension(outputs.back().path);
  }
  outputs.push_back({flags.report, ""});
  std::vector<std::string> inputs = flags.inputs;
  inputs.push_back(flags.prior);
  check_outputs(inputs, outputs);
}

// Cleans every input; a bad one is reported on its own line and the rest are still cleaned
// (--strict: the first bad one stops the command). Throws when any failed.
void run_clean(const CLI::App& command, const CleanFlags& flags) {
  if (flags.points <= 0) throw UsageError("--points: expected a positive count, got " + std::to_string(flags.points));
  check_clean_outputs(flags);
  cleaning::CleanOptions options;
  options.resample.points = flags.points;
  options.resample.seed = flags.seed;
  options.threads = resolve_threads(flags.threads);
  options.units = flags.units;
  if (!flags.up.empty()) options.floor.up = parse_up(flags.up);
  if (!flags.prior.empty()) {
    const model::TriangleMesh prior = model::read_mesh(flags.prior, model::Units::Auto);
    options.prior = cleaning::PriorSurface{prior.vertices, prior.faces};
  }
  if (flags.inputs.size() > 1 || fs::is_directory(flags.out)) fs::create_directories(flags.out);

  nlohmann::json frames = nlohmann::json::array();
  std::size_t failed = 0;
  for (const std::string& input : flags.inputs) {
    try {
      const model::PointCloud raw = cleaning::read_point_cloud(input, flags.units);
      options.source = input;
      const cleaning::CleanResult result = cleaning::clean_scan(raw, options);
      const std::string out = output_path(flags, input);
      cleaning::write_point_cloud(out, result.cloud);
      for (const auto& [key, message] : result.warnings) std::cerr << "warning: " << input << ": " << message << "\n";
      std::cout << input << " -> " << out << ": " << result.raw_points << " raw, " << result.horse_points << " horse, "
                << result.cloud.size() << " written (" << result.seconds << " s)\n";
      nlohmann::json frame = cleaning::clean_report(result);
      frame["input"] = input;
      frame["output"] = out;
      frames.push_back(std::move(frame));
    } catch (const std::exception& error) {
      if (flags.strict || flags.inputs.size() == 1) throw;
      std::cerr << error_line(command, error) << "\n";
      ++failed;
    }
  }
  if (!flags.report.empty()) {
    nlohmann::json report = {{"units", "mm"}, {"prior", flags.prior}, {"frames", frames}};
    write_file_atomically(flags.report, report.dump(2) + "\n");
  }
  if (failed > 0)
    throw Error(std::to_string(failed) + " of " + std::to_string(flags.inputs.size()) +
                " scans could not be cleaned (errors above)");
}

}  // namespace

void add_clean_command(CLI::App& app) {
  auto flags = std::make_shared<CleanFlags>();
  CLI::App* command = app.add_subcommand(
      "clean", "Remove floor, handler, lead rope and outliers from raw scans and resample them to N points");
  command->add_option("inputs", flags->inputs, "Raw scans (PLY, OBJ, OFF, PCD)")->required();
  command
      ->add_option("--out", flags->out,
                   "Output scan (.ply or .pcd) for one input; a directory (OUT/<stem>.ply) for several")
      ->required();
  command->add_option("--points", flags->points, "Points per cleaned scan")->capture_default_str();
  add_units_flag(*command, flags->units);
  command->add_option("--report", flags->report, "Write a JSON report of every step (what it removed, timings)");
  command->add_option("--prior", flags->prior,
                      "A previous registration of the same sequence (mesh, metres): decides which points are horse");
  command->add_option("--up", flags->up, "Up direction x,y,z (default: detected from the floor)");
  command->add_option("--seed", flags->seed, "Seed of the resampling")->capture_default_str();
  add_threads_flag(*command, flags->threads);
  command->add_flag("--strict", flags->strict,
                    "Stop at the first scan that cannot be cleaned (default: report it, clean the rest, exit 1)");
  command->callback([command, flags] { run_clean(*command, *flags); });
}

}  // namespace varen::cli

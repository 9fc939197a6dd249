#include "synth_foreign.h"

#include <iostream>

#include "cli_common.h"
#include "varen/model/error.h"
#include "varen/model/io/model_files.h"

namespace varen::cli {

void add_foreign_flags(CLI::App& command, ForeignFlags& flags) {
  command.add_flag("--foreign", flags.enabled,
                   "horses from the foreign generator (own anatomy, skeleton and topology) instead of the model");
  command.add_option(
      "--gait", flags.gaits,
      "with --foreign: gaits to play, in turn over horses and sequences (default: all of the gaits file)");
  command
      .add_option("--gaits-file", flags.gaits_file,
                  "with --foreign: gait definitions (default: share/configs/foreign_gaits.json)")
      ->check(CLI::ExistingFile);
  command.add_option("--vertices", flags.vertices, "with --foreign: vertex count of each horse's skin")
      ->check(whole_number(500, 100000))
      ->capture_default_str();
}

void run_foreign_dataset(const ForeignFlags& flags, const tools::SynthDatasetOptions& base,
                         const std::string& model_path, const std::string& out, bool motions_given) {
  if (motions_given)
    throw UsageError("--motions, --motions-file: the foreign horses play gaits, use --gait and --gaits-file");
  const model::BodyModel model = model::load_model(model::resolve_model_path(model_path));
  tools::ForeignDatasetOptions options;
  options.horses = base.horses;
  options.frames = base.frames;
  options.sequences_per_horse = base.sequences_per_horse;
  options.gaits = flags.gaits;
  for (const auto& [name, vertex] : model.landmarks) options.landmark_names.push_back(name);
  options.landmark_frame_fraction = base.landmark_frame_fraction;
  options.landmark_noise = base.landmark_noise;
  options.units = base.units;
  options.capture = base.capture;
  options.seed = base.seed;
  options.horse.target_vertices = flags.vertices;
  const tools::ForeignGaitLibrary gaits =
      tools::read_foreign_gaits(flags.gaits_file.empty() ? tools::default_foreign_gaits_path() : flags.gaits_file);
  const tools::ForeignDatasetSummary summary = tools::generate_foreign_dataset(gaits, out, options);
  std::cout << out << ": " << summary.horses << " foreign horses, " << summary.sequences << " sequences, "
            << summary.frames << " sequence frames, " << summary.points << " points, " << summary.landmark_frames
            << " annotated sequence frames\n";
}

}  // namespace varen::cli

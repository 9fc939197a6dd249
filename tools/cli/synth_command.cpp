// `varen synth capture`: scans meshes as the multi-camera scanner would.
// `varen synth dataset`: a whole dataset of simulated horses in the batch layout, with ground truth.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "synth_foreign.h"
#include "varen/model/error.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"
#include "varen/tools/simulator/capture_writer.h"
#include "varen/tools/simulator/part_vertices.h"
#include "varen/tools/simulator/synth_dataset.h"

namespace varen::cli {
namespace {

struct CaptureFlags {
  std::vector<std::string> meshes;
  std::string out;
  std::string units = "m";
  std::string mesh_units = "auto";
  ModelFlags model;
  std::vector<std::string> remove_parts;
  bool no_handler = false;
  bool no_floor = false;
  tools::CaptureOptions options;
};

void add_rig_flags(CLI::App& command, tools::CaptureOptions& options) {
  command.add_option("--pods", options.rig.ring_pods, "camera pods on the ring around the volume")
      ->check(whole_number(0))
      ->capture_default_str();
  command.add_option("--overhead-pods", options.rig.overhead_pods, "camera pods above the volume")
      ->check(whole_number(0))
      ->capture_default_str();
  command.add_option("--image-width", options.rig.image_width, "rays per pod across")
      ->check(whole_number(1))
      ->capture_default_str();
  command.add_option("--image-height", options.rig.image_height, "rays per pod down")
      ->check(whole_number(1))
      ->capture_default_str();
  command
      .add_option("--points-per-frame", options.points_per_frame,
                  "scale every pod's ray grid so that a frame has about this many points (0: keep the grid)")
      ->check(whole_number(0))
      ->capture_default_str();
  command.add_option("--holes", options.holes.count, "random holes on the horse surface")
      ->check(whole_number(0))
      ->capture_default_str();
  command.add_option("--range-sigma", options.noise.range_sigma, "range noise along the ray (metres)")
      ->check(real_number(0.0))
      ->capture_default_str();
  command.add_option("--outlier-fraction", options.noise.outlier_fraction, "fraction of returns that are outliers")
      ->check(real_number(0.0, false, 1.0))
      ->capture_default_str();
  command.add_option("--threads", options.threads, "worker threads (0: all cores)")->check(whole_number(0));
}

void run_capture(const CaptureFlags& flags) {
  const std::string truth_dir = (std::filesystem::path(flags.out) / "ground-truth").string();
  std::vector<OutputFile> outputs;
  for (const std::string& mesh : flags.meshes) {
    const tools::CaptureFramePaths paths =
        tools::capture_frame_paths(flags.out, truth_dir, std::filesystem::path(mesh).stem().string());
    for (const std::string* path : {&paths.scan, &paths.labels, &paths.horse_faces, &paths.mesh, &paths.capture})
      outputs.push_back({*path, mesh});
  }
  std::vector<std::string> inputs = flags.meshes;
  inputs.push_back(flags.model.path);
  check_outputs(inputs, outputs);
  tools::CaptureOptions options = flags.options;
  options.handler_enabled = !flags.no_handler;
  options.floor.enabled = !flags.no_floor;
  const model::Units units = usage_checked([&] { return model::parse_units(flags.units, "--units"); });
  if (units == model::Units::Auto) throw UsageError("--units: expected m or mm for the output, got 'auto'");
  const model::Units mesh_units = usage_checked([&] { return model::parse_units(flags.mesh_units, "--mesh-units"); });

  std::vector<model::TriangleMesh> frames;
  for (const std::string& path : flags.meshes) frames.push_back(model::read_mesh(path, mesh_units));
  for (std::size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].vertices.rows() != frames[0].vertices.rows() || frames[i].faces != frames[0].faces) {
      throw file_error(
          flags.meshes[i],
          "a sequence needs one mesh topology: this mesh's vertices or faces differ from " + flags.meshes[0] + "'s");
    }
  }
  // The model gives part names (for --remove-part and the handler's anchors) when the mesh is one of its instances.
  std::optional<model::BodyModel> body_model;
  if (!flags.model.path.empty() || !flags.remove_parts.empty()) {
    const std::string model_path = model::resolve_model_path(flags.model.path);
    body_model = load_model_flag(flags.model);
    if (body_model->num_vertices() != frames[0].vertices.rows()) {
      if (!flags.remove_parts.empty()) {
        throw file_error(flags.meshes[0], "--remove-part needs a mesh of model " + model_path + " (" +
                                              std::to_string(body_model->num_vertices()) + " vertices), got " +
                                              std::to_string(frames[0].vertices.rows()) + " vertices");
      }
      body_model.reset();
    }
  }
  if (body_model && !flags.remove_parts.empty()) {
    options.removed_vertices = tools::part_vertices(*body_model, flags.remove_parts);
  }
  if (options.floor.enabled) {
    // The horse and its floor tilt together against the level rig; the ground truth is the tilted mesh.
    const Eigen::Matrix3d tilt = tools::random_floor_tilt(options.floor.max_tilt_degrees, options.seed);
    const Eigen::MatrixX3d& first = frames[0].vertices;
    const Eigen::Vector3d pivot(0.5 * (first.col(0).maxCoeff() + first.col(0).minCoeff()), first.col(1).minCoeff(),
                                0.5 * (first.col(2).maxCoeff() + first.col(2).minCoeff()));
    for (model::TriangleMesh& frame : frames) tools::rotate_mesh(frame, tilt, pivot);
    options.floor.normal = tilt * Eigen::Vector3d::UnitY();
  }
  const tools::HorseAnchors anchors =
      tools::find_horse_anchors(frames[0], Eigen::Vector3d::UnitY(), body_model ? &body_model->parts : nullptr);
  const tools::CaptureLayout layout = tools::plan_capture(frames[0], anchors, options, frames);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string stem = std::filesystem::path(flags.meshes[i]).stem().string();
    const tools::ScanCapture scan = tools::capture_frame(frames[i], layout, static_cast<int>(i));
    nlohmann::json extra = {{"source_mesh", flags.meshes[i]}, {"frame_index", i}};
    if (!flags.remove_parts.empty()) extra["removed_parts"] = flags.remove_parts;
    tools::write_capture_frame(tools::capture_frame_paths(flags.out, truth_dir, stem), scan, frames[i], layout, units,
                               extra);
    std::cout << stem << ": " << scan.size() << " points\n";
  }
}

void add_capture_command(CLI::App& synth) {
  auto flags = std::make_shared<CaptureFlags>();
  CLI::App* command = synth.add_subcommand(
      "capture",
      "scan meshes (one frame each; several meshes of one topology form a sequence) with the simulated scanner; "
      "writes OUT/<stem>.ply and the ground truth under OUT/ground-truth/");
  command->add_option("--mesh", flags->meshes, "input meshes (PLY/OBJ/OFF), in sequence order")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--out", flags->out, "output directory")->required();
  command->add_option("--units", flags->units, "units of the written scans: m or mm")->capture_default_str();
  command->add_option("--mesh-units", flags->mesh_units, "units of the input meshes: m, mm or auto")
      ->capture_default_str();
  command->add_option("--seed", flags->options.seed, "random seed (same seed, same bytes)")->capture_default_str();
  add_model_flag(*command, flags->model,
                 "model whose instances the meshes are (part names for --remove-part and the handler); "
                 "default: the default model when --remove-part is given");
  command->add_option("--remove-part", flags->remove_parts,
                      "model parts (and their descendants) that return no points, e.g. Head or LFLeg1");
  command->add_flag("--no-handler", flags->no_handler, "no handler and no lead rope");
  command->add_flag("--no-floor", flags->no_floor, "no floor");
  command
      ->add_option("--max-tilt", flags->options.floor.max_tilt_degrees,
                   "largest tilt of the floor (and the horse on it) against the rig, degrees")
      ->check(real_number(0.0, false, 10.0))
      ->capture_default_str();
  add_rig_flags(*command, flags->options);
  command->callback([flags] { run_capture(*flags); });
}

struct DatasetFlags {
  std::string out;
  ModelFlags model;
  std::string motions_file;
  std::string units = "m";
  bool no_handler = false;
  tools::SynthDatasetOptions options;
  ForeignFlags foreign;
};

void run_dataset(DatasetFlags flags) {
  tools::SynthDatasetOptions& options = flags.options;
  options.units = usage_checked([&] { return model::parse_units(flags.units, "--units"); });
  if (options.units == model::Units::Auto) throw UsageError("--units: expected m or mm for the output, got 'auto'");
  options.capture.handler_enabled = !flags.no_handler;
  if (flags.foreign.enabled) {
    run_foreign_dataset(flags.foreign, options, flags.model.path, flags.out,
                        !options.motions.empty() || !flags.motions_file.empty());
    return;
  }
  if (!flags.foreign.gaits.empty() || !flags.foreign.gaits_file.empty())
    throw UsageError("--gait, --gaits-file: need --foreign");
  const model::BodyModel body_model = load_model_flag(flags.model);
  const std::string motions_path = flags.motions_file.empty() ? tools::default_motions_path() : flags.motions_file;
  const tools::MotionLibrary motions = tools::read_motions(motions_path);
  const tools::SynthDatasetSummary summary = tools::generate_synth_dataset(body_model, motions, flags.out, options);
  std::cout << flags.out << ": " << summary.horses << " horses, " << summary.sequences << " sequences, "
            << summary.frames << " sequence frames, " << summary.points << " points, " << summary.landmark_frames
            << " annotated sequence frames\n";
}

void add_dataset_command(CLI::App& synth) {
  auto flags = std::make_shared<DatasetFlags>();
  flags->options.capture.points_per_frame = 60000;
  CLI::App* command = synth.add_subcommand(
      "dataset",
      "simulate horses (random betas, offsets the model cannot express) with a prototype scan and motion sequences "
      "each, in the batch layout OUT/<horse>/{prototype,sequences/<motion>}/; ground truth under OUT/ground-truth/");
  command->add_option("--out", flags->out, "output directory")->required();
  add_model_flag(*command, flags->model, "body model (default: the default horse model)");
  command->add_option("--horses", flags->options.horses, "number of horses")
      ->check(whole_number(1))
      ->capture_default_str();
  command->add_option("--frames", flags->options.frames, "frames per sequence")
      ->check(whole_number(1))
      ->capture_default_str();
  command->add_option("--sequences-per-horse", flags->options.sequences_per_horse, "motion sequences per horse")
      ->check(whole_number(0))
      ->capture_default_str();
  command->add_option("--motions", flags->options.motions,
                      "motions to play, in turn over horses and sequences (default: all of the motions file)");
  command->add_option("--motions-file", flags->motions_file, "motion definitions (default: share/configs/motions.json)")
      ->check(CLI::ExistingFile);
  command->add_option("--seed", flags->options.seed, "random seed (same seed, same bytes)")->capture_default_str();
  command->add_option("--units", flags->units, "units of the written scans: m or mm")->capture_default_str();
  command
      ->add_option("--landmark-fraction", flags->options.landmark_frame_fraction,
                   "share of sequence frames with landmarks (at least one per sequence)")
      ->check(real_number(0.0, false, 1.0))
      ->capture_default_str();
  command->add_flag("--no-handler", flags->no_handler, "no handler and no lead rope");
  add_rig_flags(*command, flags->options.capture);
  add_foreign_flags(*command, flags->foreign);
  command->callback([flags] { run_dataset(*flags); });
}

}  // namespace

void add_synth_command(CLI::App& app) {
  CLI::App* synth = app.add_subcommand("synth", "simulated scans with ground truth");
  synth->require_subcommand(1);
  add_capture_command(*synth);
  add_dataset_command(*synth);
}

}  // namespace varen::cli

// `varen track SEQ_DIR --prototype PARAMS.json --out DIR`: track a sequence with the shape fixed.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/params_io.h"
#include "varen/model/io/personal_shape_io.h"
#include "varen/model/personal_shape.h"
#include "varen/registration/fit_acceptance.h"
#include "varen/registration/fit_io.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/schedule.h"
#include "varen/registration/tracking.h"

namespace varen::cli {
namespace {

struct TrackFlags {
  ModelFlags model;
  std::string sequence, prototype, landmarks, config, out, personal_shape;
  model::Units units = model::Units::Auto;
  int threads = 0;
};

// The scans of a sequence folder in name order (frame stems sort in time order).
std::vector<std::filesystem::path> frame_files(const std::string& dir) {
  if (!std::filesystem::is_directory(dir)) throw file_error(dir, "not a folder of scans");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (entry.is_regular_file() && (ext == ".ply" || ext == ".pcd" || ext == ".obj" || ext == ".off"))
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw file_error(dir, "no scans (.ply, .pcd, .obj, .off) in the folder");
  return files;
}

// Refuses, before any work, an output that would overwrite a frame or another input (`track seq
// --out seq`), or two frames of one stem (a.ply and a.pcd) writing the same files.
void check_track_outputs(const TrackFlags& flags, const std::vector<std::filesystem::path>& files) {
  std::vector<std::string> inputs = {flags.prototype, flags.personal_shape, flags.landmarks, flags.config,
                                     flags.model.path};
  std::vector<OutputFile> outputs;
  for (const std::filesystem::path& file : files) {
    inputs.push_back(file.string());
    for (const std::string& path : registration::fit_output_paths(flags.out, file.stem().string()))
      outputs.push_back({path, file.string()});
  }
  check_outputs(inputs, outputs);
}

}  // namespace

void add_track_command(CLI::App& app) {
  auto flags = std::make_shared<TrackFlags>();
  CLI::App* track = app.add_subcommand("track",
                                       "Track the model through a sequence of scans with the prototype's shape; "
                                       "writes <frame>.params.json, <frame>.ply, <frame>.metrics.json per frame");
  track->add_option("sequence", flags->sequence, "Folder of scans, one per frame, in name order")->required();
  track->add_option("--prototype", flags->prototype, "Prototype params JSON (from `varen fit`): shape and first pose")
      ->required();
  track->add_option("--personal-shape", flags->personal_shape,
                    "The horse's personal shape (<stem>.personal_shape.npy of `varen fit --personal-shape`): "
                    "tracked, and written, with it");
  track->add_option("--landmarks", flags->landmarks, "Per-sequence landmarks JSON (frame stem -> landmarks)");
  track->add_option("--config", flags->config, "Annealing schedule JSON (default: share/configs/tracking.json)");
  track->add_option("--out", flags->out, "Output folder")->required();
  add_model_flag(*track, flags->model);
  add_units_flag(*track, flags->units);
  add_threads_flag(*track, flags->threads);
  track->callback([flags] {
    const std::vector<std::filesystem::path> files = frame_files(flags->sequence);
    check_track_outputs(*flags, files);
    const model::BodyModel body =
        flags->personal_shape.empty()
            ? load_model_flag(flags->model, true)
            : [&] {
                const model::BodyModel base = load_model_flag(flags->model, true);
                return model::with_personal_shape(base, model::read_personal_shape(flags->personal_shape, base),
                                                  flags->personal_shape);
              }();
    const model::Params prototype = model::read_params(flags->prototype, body);
    std::map<std::string, registration::Landmarks> landmarks;
    if (!flags->landmarks.empty()) landmarks = registration::read_sequence_landmarks(flags->landmarks, &body);
    const registration::Schedule schedule = registration::read_schedule(
        flags->config.empty() ? registration::shipped_schedule_path("tracking") : flags->config, body);
    registration::FitOptions options;
    options.threads = resolve_threads(flags->threads);
    // Every frame is read and checked before the first is fitted, so a bad frame fails the command
    // before it writes anything; then frames are read again one at a time so a long sequence never
    // sits in memory.
    for (const std::filesystem::path& file : files)
      if (cleaning::read_point_cloud(file.string(), flags->units).empty())
        throw file_error(file.string(), "the scan has no points");
    // A refused frame is not written and not tracked from: the next frame starts from the last
    // accepted one (track_sequence), as `varen register` does with a diverged frame.
    std::vector<std::string> refused;
    registration::track_sequence(
        body, files.size(), prototype, schedule, options,
        [&](const registration::SequenceFrame& frame) -> std::optional<model::Params> {
          const std::filesystem::path& file = files[frame.index()];
          const std::string stem = file.stem().string();
          const model::PointCloud scan = cleaning::read_point_cloud(file.string(), flags->units);
          const auto marks = landmarks.find(stem);
          const registration::FitResult result =
              frame.fit(scan, marks == landmarks.end() ? registration::Landmarks{} : marks->second);
          const std::string rejection = registration::fit_rejection(result, schedule.acceptance, schedule.source);
          if (!rejection.empty()) {
            std::cerr << "error: " << file.string() << ": the fit is refused, nothing written: " << rejection << "\n";
            refused.push_back(stem);
            return std::nullopt;
          }
          registration::write_fit_outputs(flags->out, stem, body, result);
          std::cout << stem << ": scan-to-mesh median " << result.metrics.scan_to_mesh.median << " mm, mean "
                    << result.metrics.scan_to_mesh.mean << " mm, " << result.seconds << " s\n";
          return result.params;
        });
    if (!refused.empty())
      throw file_error(flags->sequence, std::to_string(refused.size()) + " of " + std::to_string(files.size()) +
                                            " frames refused (first: " + refused.front() + "); the others are written");
  });
}

}  // namespace varen::cli

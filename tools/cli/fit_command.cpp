// `varen fit SCAN --out DIR`: prototype fit of shape and pose to one scan (registration/prototype_fit.h).

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/model_preparation.h"
#include "varen/model/io/personal_shape_io.h"
#include "varen/registration/fit_acceptance.h"
#include "varen/registration/fit_io.h"
#include "varen/registration/landmark_placement.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/personal_shape_fit.h"
#include "varen/registration/prototype_fit.h"
#include "varen/registration/refine_config.h"
#include "varen/registration/refine_io.h"
#include "varen/registration/schedule.h"

namespace varen::cli {
namespace {

struct FitFlags {
  ModelFlags model;
  std::string scan, landmarks, config, out, personal_shape_config;
  bool personal_shape = false;
  model::Units units = model::Units::Auto;
  int threads = 0;
};

// Refuses, before any work, an output that would overwrite an input (`fit out/scan.ply --out out`).
void check_fit_outputs(const FitFlags& flags) {
  const std::string stem = std::filesystem::path(flags.scan).stem().string();
  std::vector<OutputFile> outputs;
  for (const std::string& path : registration::fit_output_paths(flags.out, stem)) outputs.push_back({path, ""});
  if (flags.personal_shape) {
    for (const std::string& path : registration::refine_output_paths(flags.out, stem + ".refined"))
      outputs.push_back({path, ""});
    outputs.push_back({(std::filesystem::path(flags.out) / (stem + ".personal_shape.npy")).string(), ""});
    if (!flags.landmarks.empty())
      outputs.push_back({(std::filesystem::path(flags.out) / (stem + ".landmark_definitions.json")).string(), ""});
  }
  check_outputs({flags.scan, flags.landmarks, flags.config, flags.personal_shape_config, flags.model.path}, outputs);
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto flags = std::make_shared<FitFlags>();
  CLI::App* fit = app.add_subcommand("fit",
                                     "Fit shape and pose of the model to one scan (prototype fit); writes "
                                     "<stem>.params.json, <stem>.ply and <stem>.metrics.json into --out; with "
                                     "--personal-shape also <stem>.personal_shape.npy and the refined mesh");
  fit->add_option("scan", flags->scan, "Scan (PLY, OBJ, OFF or PCD), ideally cleaned with `varen clean`")->required();
  fit->add_option("--landmarks", flags->landmarks,
                  "Landmarks JSON (>= 3 for the rigid initialisation; without, a principal-axes search)");
  fit->add_option("--config", flags->config, "Annealing schedule JSON (default: share/configs/prototype.json)");
  fit->add_option("--out", flags->out, "Output folder")->required();
  fit->add_flag("--personal-shape", flags->personal_shape,
                "Refine the fit into the horse's personal shape (rest-pose displacements for `varen track "
                "--personal-shape`): writes <stem>.personal_shape.npy (V x 3 float64, metres), "
                "<stem>.refined.ply, <stem>.refined.metrics.json; with --landmarks also "
                "<stem>.landmark_definitions.json, each landmark at the vertex of the personal shape nearest its "
                "annotation (for `varen track --landmark-definitions`)");
  fit->add_option("--personal-shape-config", flags->personal_shape_config,
                  "Refinement JSON of the personal shape (default: share/configs/personal_shape.json)");
  add_model_flag(*fit, flags->model);
  add_units_flag(*fit, flags->units);
  add_threads_flag(*fit, flags->threads);
  fit->callback([flags] {
    check_fit_outputs(*flags);
    const model::BodyModel body = load_model_flag(flags->model, true);
    const model::PointCloud scan = cleaning::read_point_cloud(flags->scan, flags->units);
    if (scan.empty()) throw file_error(flags->scan, "the scan has no points");
    const registration::Landmarks landmarks =
        flags->landmarks.empty() ? registration::Landmarks{} : registration::read_landmarks(flags->landmarks, &body);
    const registration::Schedule schedule = registration::read_schedule(
        flags->config.empty() ? registration::shipped_schedule_path("prototype") : flags->config, body);
    registration::FitOptions options;
    options.threads = resolve_threads(flags->threads);
    const registration::FitResult result = registration::fit_prototype(body, scan, landmarks, schedule, options);
    const std::string rejection = registration::fit_rejection(result, schedule.acceptance, schedule.source);
    if (!rejection.empty()) throw file_error(flags->scan, "the fit is refused, nothing written: " + rejection);
    const std::string stem = std::filesystem::path(flags->scan).stem().string();
    registration::write_fit_outputs(flags->out, stem, body, result);
    std::cout << stem << ": scan-to-mesh mean " << result.metrics.scan_to_mesh.mean << " mm, mesh-to-scan mean "
              << result.metrics.mesh_to_scan.mean << " mm, " << result.seconds << " s\n";
    if (!flags->personal_shape) return;
    registration::RefineOptions refine = registration::read_refine_options(
        flags->personal_shape_config.empty() ? registration::shipped_personal_shape_config_path()
                                             : flags->personal_shape_config);
    refine.threads = options.threads;
    const registration::PersonalShapeResult personal =
        registration::fit_personal_shape(body, result.params, scan, refine);
    registration::write_refine_outputs(flags->out, stem + ".refined", body.faces, personal.refinement);
    model::write_personal_shape((std::filesystem::path(flags->out) / (stem + ".personal_shape.npy")).string(),
                                personal.displacements, body);
    if (!landmarks.empty()) {
      model::write_landmark_definitions(
          (std::filesystem::path(flags->out) / (stem + ".landmark_definitions.json")).string(), body,
          registration::placed_landmark_vertices(body, personal.refinement.vertices, landmarks));
    }
    std::cout << stem << ": personal shape: refined scan-to-mesh mean " << personal.refinement.metrics.scan_to_mesh.mean
              << " mm, largest rest displacement " << 1e3 * personal.displacements.rowwise().norm().maxCoeff()
              << " mm\n";
  });
}

}  // namespace varen::cli

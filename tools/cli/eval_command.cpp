// `varen eval OUT [--ground-truth GT] [--config C.json] [--quality-config Q.json] [--model M]`:
// accuracy of a batch run.
//
// Measures every frame of the output tree of `varen register` against its scan (Chamfer,
// mesh-to-scan and scan-to-mesh distances over the evaluation vertex subset) and, with
// --ground-truth, against the simulator's ground truth (vertex errors of the model fit and the
// refined mesh, over the subset and where the scan has data: a scan point within the quality
// config's coverage radius, by default the run's quality config) and, for a true mesh of any
// topology, the surface distances both ways and the correspondence drift; writes OUT/eval.json
// OUT/eval.csv and OUT/eval-summary.csv (docs/FORMATS.md "Evaluation outputs").

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "varen/registration/frame_quality.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/evaluation/accuracy.h"
#include "varen/tools/evaluation/accuracy_io.h"
#include "varen/tools/evaluation/evaluation_subset.h"

namespace varen::cli {
namespace {

struct EvalFlags {
  ModelFlags model;
  std::string out, ground_truth, config, quality_config;
  int threads = 0;
  double sample_area_mm2 = tools::SurfaceDistanceOptions().sample_area * 1e6;
};

void print_group(const std::string& name, const tools::GroupSummary& g) {
  std::printf("%s: %d frames, %d ok, %d failed", name.c_str(), g.frames, g.ok_frames, g.failed_frames);
  if (g.ok_frames > 0) {
    std::printf("; Chamfer %.2f mm, mesh-to-scan %.2f mm (max %.2f), scan-to-mesh %.2f mm", g.chamfer_mm,
                g.mesh_to_scan_mean_mm, g.mesh_to_scan_max_mm, g.scan_to_mesh_mean_mm);
  }
  if (g.vertex_error_frames > 0) {
    std::printf("; vertex error %.2f mm (max %.2f): model fit %.2f mm", g.vertex_error_mean_mm, g.vertex_error_max_mm,
                g.model_vertex_error_mean_mm);
    if (g.refined_frames > 0) std::printf(", refined %.2f mm", g.refined_vertex_error_mean_mm);
    if (g.with_data_frames > 0) {
      std::printf("; where the scan has data: model fit %.2f mm", g.model_with_data_mean_mm);
      if (g.refined_frames > 0) std::printf(", refined %.2f mm", g.refined_with_data_mean_mm);
    }
  }
  if (g.surface_frames > 0) {
    std::printf("; to the true surface: model fit %.2f mm", g.model_surface.to_truth_subset.mean);
    if (g.surface_refined_frames > 0) std::printf(", refined %.2f mm", g.refined_surface.to_truth_subset.mean);
    std::printf("; true surface to model fit %.2f mm", g.model_surface.from_truth_subset.mean);
    if (g.surface_refined_frames > 0) std::printf(", to refined %.2f mm", g.refined_surface.from_truth_subset.mean);
    if (g.model_surface.to_truth_seen.count > 0) {
      std::printf("; the whole horse where the scan saw it, to / from the true surface: model fit %.2f / %.2f mm",
                  g.model_surface.to_truth_seen.mean, g.model_surface.from_truth_seen.mean);
      if (g.surface_refined_frames > 0)
        std::printf(", refined %.2f / %.2f mm", g.refined_surface.to_truth_seen.mean,
                    g.refined_surface.from_truth_seen.mean);
    }
  }
  if (g.drift_frames > 0) {
    std::printf("; drift median (p95): model fit %.2f (%.2f) mm", g.model_drift.median, g.model_drift.p95);
    if (g.drift_refined_frames > 0)
      std::printf(", refined %.2f (%.2f) mm", g.refined_drift.median, g.refined_drift.p95);
  }
  std::printf("\n");
}

}  // namespace

void add_batch_eval_command(CLI::App& app) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* eval = app.add_subcommand(
      "eval",
      "Chamfer and mesh-to-scan distances (and vertex errors against ground truth) of a `varen register` "
      "output tree over the evaluation vertex subset; writes OUT/eval.json, OUT/eval.csv and OUT/eval-summary.csv");
  eval->add_option("out", flags->out, "Output folder of `varen register`")->required();
  eval->add_option("--ground-truth", flags->ground_truth,
                   "Ground-truth tree of the simulator (e.g. examples/horses/ground-truth): adds surface distances, "
                   "drift and, for true meshes of the model's topology, vertex errors");
  eval->add_option("--sample-area-mm2", flags->sample_area_mm2,
                   "True surface area per sample for the true-surface-to-registration distance (mm^2)")
      ->check(real_number(0.0, true))
      ->capture_default_str();
  eval->add_option("--config", flags->config, "Evaluation subset JSON (default: share/configs/evaluation.json)");
  eval->add_option("--quality-config", flags->quality_config,
                   "Frame quality JSON whose coverage_radius_mm says where the scan has data (default: the run's, from "
                   "summary.json, else share/configs/quality.json)");
  add_model_flag(*eval, flags->model);
  add_threads_flag(*eval, flags->threads);
  eval->callback([flags] {
    const tools::BatchOutputs outputs = tools::read_batch_outputs(flags->out);
    const model::BodyModel body = load_model_flag(flags->model);
    const tools::EvaluationConfig config =
        tools::read_evaluation_config(flags->config.empty() ? tools::default_evaluation_config_path() : flags->config);
    tools::EvaluationOptions options;
    options.ground_truth_dir = flags->ground_truth;
    options.surface.sample_area = 1e-6 * flags->sample_area_mm2;
    const std::string quality_path =
        flags->quality_config.empty() ? tools::run_quality_config_path(outputs) : flags->quality_config;
    options.coverage_radius = registration::read_quality_config(quality_path, body).coverage_radius;
    options.threads = resolve_threads(flags->threads);
    const tools::EvaluationResult result = tools::evaluate_batch_outputs(outputs, body, config, options);
    tools::write_evaluation(flags->out, result);
    print_group("sequences", result.run);
    if (result.prototype_summary.frames > 0) print_group("prototypes", result.prototype_summary);
    if (!options.ground_truth_dir.empty())
      std::printf("where the scan has data: a scan point within %.1f mm (%s)\n", 1e3 * options.coverage_radius,
                  quality_path.c_str());
    for (const std::string& note : result.notes) std::cout << "note: " << note << "\n";
    const std::filesystem::path dir(flags->out);
    std::cout << "wrote " << (dir / "eval.json").string() << ", " << (dir / "eval.csv").string() << " and "
              << (dir / "eval-summary.csv").string() << "\n";
  });
}

}  // namespace varen::cli

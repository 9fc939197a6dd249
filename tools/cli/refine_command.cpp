// `varen refine SCAN --params P.json --out DIR`: model-free refinement of a model fit at full
// resolution (registration/refine.h) and the frame's quality flags (registration/frame_quality.h).

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/error.h"
#include "varen/model/io/params_io.h"
#include "varen/registration/frame_quality.h"
#include "varen/registration/refine.h"
#include "varen/registration/refine_config.h"
#include "varen/registration/refine_io.h"

namespace varen::cli {
namespace {

struct RefineFlags {
  ModelFlags model;
  std::string scan, params, config, quality, out;
  model::Units units = model::Units::Auto;
  int threads = 0;
};

void run_refine(const RefineFlags& flags) {
  const std::string stem = std::filesystem::path(flags.scan).stem().string();
  std::vector<OutputFile> outputs;
  for (const std::string& path : registration::refine_output_paths(flags.out, stem)) outputs.push_back({path, ""});
  check_outputs({flags.scan, flags.params, flags.config, flags.quality, flags.model.path}, outputs);
  const model::BodyModel body = load_model_flag(flags.model);
  const model::Params params = model::read_params(flags.params, body);
  const model::PointCloud scan = cleaning::read_point_cloud(flags.scan, flags.units);
  if (scan.empty()) throw file_error(flags.scan, "the scan has no points");
  registration::RefineOptions options = registration::read_refine_options(
      flags.config.empty() ? registration::shipped_refine_config_path() : flags.config);
  options.threads = resolve_threads(flags.threads);
  const registration::QualityConfig quality_config = registration::read_quality_config(
      flags.quality.empty() ? registration::shipped_quality_config_path() : flags.quality, body);
  const registration::RefineResult result = registration::refine_registration(body, params, scan, options);
  const registration::FrameQuality quality =
      registration::assess_frame_quality(body, result.vertices, scan, quality_config);
  registration::write_refine_outputs(flags.out, stem, body.faces, result, &quality);
  std::cout << stem << ": scan-to-mesh mean " << result.metrics.scan_to_mesh.mean << " mm (model fit "
            << result.model_metrics.scan_to_mesh.mean << " mm), " << result.seconds << " s";
  for (const registration::QualityFlag& flag : quality.flags)
    std::cout << "; flag " << flag.code << ": " << flag.reason;
  std::cout << "\n";
}

}  // namespace

void add_refine_command(CLI::App& app) {
  auto flags = std::make_shared<RefineFlags>();
  CLI::App* refine = app.add_subcommand(
      "refine",
      "Refine a model fit at full resolution (ARAP + coupling to the model) and flag missing parts; writes "
      "<stem>.ply (with displacement_mm), <stem>.displacement.npy (V x 3 float32, metres) and "
      "<stem>.metrics.json into --out");
  refine->add_option("scan", flags->scan, "Scan (PLY, OBJ, OFF or PCD), cleaned with `varen clean`")->required();
  refine->add_option("--params", flags->params, "Model fit of the scan (params JSON of `varen fit` or `varen track`)")
      ->required();
  refine->add_option("--config", flags->config, "Refinement options JSON (default: share/configs/refine.json)");
  refine->add_option("--quality", flags->quality, "Frame quality config JSON (default: share/configs/quality.json)");
  refine->add_option("--out", flags->out, "Output folder")->required();
  add_model_flag(*refine, flags->model);
  add_units_flag(*refine, flags->units);
  add_threads_flag(*refine, flags->threads);
  refine->callback([flags] { run_refine(*flags); });
}

}  // namespace varen::cli

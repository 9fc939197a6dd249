// `varen report OUT [--out OUT/report.html]`: a self-contained HTML report of a batch run.
//
// Reads OUT/eval.json when present (`varen eval`), otherwise evaluates in memory first (with
// --model, --config and --ground-truth as in `varen eval`; nothing but the report is written).

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "varen/model/io/atomic_file.h"
#include "varen/registration/frame_quality.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/evaluation/accuracy.h"
#include "varen/tools/evaluation/accuracy_io.h"
#include "varen/tools/evaluation/evaluation_subset.h"
#include "varen/tools/report/report_html.h"

namespace varen::cli {
namespace {

struct ReportFlags {
  ModelFlags model;
  std::string out, html, ground_truth, config, view = "side";
  double clip_mm = 40.0;
  int threads = 0;
};

}  // namespace

void add_report_command(CLI::App& app) {
  auto flags = std::make_shared<ReportFlags>();
  CLI::App* report = app.add_subcommand(
      "report",
      "One self-contained report.html of a `varen register` output tree: summaries, per-sequence tables and "
      "error plots, failures and flags, pictures of the worst and median frame of each sequence");
  report->add_option("out", flags->out, "Output folder of `varen register`")->required();
  report->add_option("--out", flags->html, "The HTML file to write (default: OUT/report.html)");
  report->add_option("--clip-mm", flags->clip_mm, "Top of the heat map's colour scale (mm)")
      ->check(real_number(0.0, true))
      ->capture_default_str();
  report->add_option("--view", flags->view, "View of the pictures: side, front, top, three-quarter")
      ->capture_default_str();
  report->add_option("--ground-truth", flags->ground_truth, "Ground-truth tree, when OUT/eval.json is absent");
  report->add_option("--config", flags->config, "Evaluation subset JSON, when OUT/eval.json is absent");
  add_model_flag(*report, flags->model);
  add_threads_flag(*report, flags->threads);
  report->callback([flags] {
    const tools::BatchOutputs outputs = tools::read_batch_outputs(flags->out);
    tools::ReportOptions options;
    options.figure.clip_mm = flags->clip_mm;
    options.figure.view = tools::parse_view_name(flags->view);
    const std::filesystem::path eval_json = std::filesystem::path(flags->out) / "eval.json";
    tools::EvaluationResult evaluation;
    if (std::filesystem::is_regular_file(eval_json)) {
      evaluation = tools::read_evaluation_json(eval_json.string());
    } else {
      const model::BodyModel body = load_model_flag(flags->model);
      const tools::EvaluationConfig config = tools::read_evaluation_config(
          flags->config.empty() ? tools::default_evaluation_config_path() : flags->config);
      tools::EvaluationOptions evaluation_options;
      evaluation_options.ground_truth_dir = flags->ground_truth;
      evaluation_options.threads = resolve_threads(flags->threads);
      evaluation_options.coverage_radius =
          registration::read_quality_config(tools::run_quality_config_path(outputs), body).coverage_radius;
      evaluation = tools::evaluate_batch_outputs(outputs, body, config, evaluation_options);
    }
    const std::string path =
        flags->html.empty() ? (std::filesystem::path(flags->out) / "report.html").string() : flags->html;
    write_file_atomically(path, tools::report_html(outputs, evaluation, options));
    std::cout << "wrote " << path << "\n";
  });
}

}  // namespace varen::cli

// `varen register DATASET --out OUT`: batch registration of a dataset (tools/batch_register.h).

#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "output_check.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/model_files.h"
#include "varen/tools/batch/dataset_layout.h"
#include "varen/tools/batch/progress.h"
#include "varen/tools/batch/register_config.h"
#include "varen/tools/batch/register_dataset.h"

namespace varen::cli {
namespace {

struct RegisterFlags {
  ModelFlags model;
  std::string dataset, out, config, shard = "0/1";
  model::Units units = model::Units::Auto;
  int threads = 0;
  int jobs = 1;
  bool resume = false, strict = false, quiet = false, log_json = false, export_flagged = false;
  std::vector<std::string> command_line;
};

void run_register(const RegisterFlags& flags) {
  check_output_folder(flags.dataset, flags.out);
  tools::BatchOptions options;
  options.shard = usage_checked([&] { return tools::parse_shard(flags.shard, "--shard"); });
  if (flags.jobs < 1) throw UsageError("--jobs: expected a positive count, got " + std::to_string(flags.jobs));
  options.jobs = flags.jobs;
  options.threads = resolve_threads(flags.threads);
  options.resume = flags.resume;
  options.units = flags.units;
  options.model_path = model::resolve_model_path(flags.model.path);
  options.command_line = flags.command_line;
  if (flags.model.low_res_vertices > 0 || !flags.model.axes.empty() || !flags.model.landmark_definitions.empty())
    options.model_preparation = std::to_string(flags.model.low_res_vertices) + "\n" + flags.model.axes + "\n" +
                                (flags.model.landmark_definitions.empty()
                                     ? std::string()
                                     : read_file(flags.model.landmark_definitions));
  const model::BodyModel body = load_model_flag(flags.model, true);
  tools::RegisterConfig config = tools::read_register_config(flags.config, body);
  if (flags.export_flagged) config.screening.export_flagged = true;
  const tools::DatasetLayout layout = tools::read_dataset_layout(flags.dataset);

  const tools::ProgressStyle style =
      tools::choose_progress_style(::isatty(STDERR_FILENO) != 0, flags.quiet, flags.log_json);
  // Progress and the final line go to stderr, like every other log of the toolkit.
  tools::ProgressReporter progress(std::cerr, style, tools::plan_batch(layout, options.shard).work_items());
  const tools::BatchSummary summary = tools::register_dataset(body, layout, flags.out, config, options, progress);
  const std::string line =
      std::to_string(summary.frames_ok) + " of " + std::to_string(summary.frames) + " frames registered (" +
      std::to_string(summary.frames_resumed) + " from an earlier run), " + std::to_string(summary.frames_failed) +
      " failed, " + std::to_string(summary.frames_exported) + " exported (" + std::to_string(summary.frames_withheld) +
      " withheld), " + std::to_string(summary.prototypes_failed) + " prototypes failed; " + summary.summary_path;
  progress.finish(line);
  // A shard with no sequence and no prototype of its own (more shards than sequences) has done its part.
  const bool had_work = summary.frames > 0 || summary.horses > 0;
  const bool nothing_succeeded =
      had_work && summary.frames_ok == 0 && (summary.frames > 0 || summary.prototypes_ok == 0);
  if (nothing_succeeded) throw Error("nothing was registered (see " + summary.summary_path + ")");
  if (flags.strict && summary.any_failure())
    throw Error("--strict: " + std::to_string(summary.failures.size()) + " failures (see " + summary.summary_path +
                ")");
}

}  // namespace

void add_register_command(CLI::App& app) {
  auto flags = std::make_shared<RegisterFlags>();
  CLI::App* command = app.add_subcommand(
      "register",
      "Register a whole dataset: fit each horse's prototype, track every sequence; per-frame params, "
      "meshes and metrics, per-sequence summary.csv and alignments.npz, summary.json");
  command
      ->add_option("dataset", flags->dataset,
                   "Dataset folder: <horse>/prototype/<scan>, <horse>/sequences/<seq>/<frame>")
      ->required();
  command->add_option("--out", flags->out, "Output folder")->required();
  command->add_option("--config", flags->config,
                      "Run config JSON naming the schedules (default: share/configs/register.json)");
  command->add_option("--jobs", flags->jobs, "Sequences registered in parallel (threads per job: --threads / --jobs)")
      ->capture_default_str();
  command
      ->add_option("--shard", flags->shard,
                   "Do shard i of N (0 <= i < N) of the sequences, e.g. $SLURM_ARRAY_TASK_ID/8")
      ->capture_default_str();
  command->add_flag("--resume", flags->resume,
                    "Keep complete, valid outputs of an earlier run of the same model, config and item inputs; "
                    "recompute the rest (summary.json \"recomputed\" says why)");
  command->add_flag("--export-flagged", flags->export_flagged,
                    "Put frames flagged as far from their scan (withheld_flags of the config) into alignments.npz "
                    "too");
  command->add_flag("--strict", flags->strict, "Exit non-zero when any prototype or frame failed");
  command->add_flag("--quiet", flags->quiet, "No progress output, only the final line");
  command->add_flag("--log-json", flags->log_json, "Progress as one JSON object per line (stderr)");
  add_model_flag(*command, flags->model);
  add_units_flag(*command, flags->units);
  add_threads_flag(*command, flags->threads);
  command->callback([flags] {
    flags->command_line = own_command_line();
    run_register(*flags);
  });
}

}  // namespace varen::cli

// `varen learn shape OUT` and `varen learn deformations OUT --kind K`: a model learned from the
// registrations of a `varen register` run (learning/): the prototypes' shape space, and the
// tracked frames' pose-dependent deformer. Each writes a model archive that every --model loads
// and a JSON report beside it (docs/FORMATS.md "Learned models").

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "varen/learning/deformation_learning.h"
#include "varen/learning/learning_report.h"
#include "varen/learning/shape_learning.h"
#include "varen/learning/training_set.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/model_files.h"
#include "varen/model/stopwatch.h"
#include "varen/tools/batch/run_outputs.h"

namespace varen::cli {
namespace {

namespace fs = std::filesystem;

struct LearnFlags {
  std::string run, out, model_path, config, kind = "muscles";
  int holdout_every = 0;
  std::vector<std::string> holdout_horses;
};

// --model, else the model the run recorded in summary.json when that file exists, else the default.
std::string run_model_path(const tools::BatchOutputs& outputs, const std::string& flag) {
  if (!flag.empty()) return model::resolve_model_path(flag);
  const nlohmann::json& summary = outputs.summary;
  if (summary.is_object() && summary.contains("model") && summary["model"].is_object() &&
      summary["model"].contains("path") && summary["model"]["path"].is_string()) {
    const std::string path = summary["model"]["path"].get<std::string>();
    if (fs::exists(path)) return path;
  }
  return model::resolve_model_path("");
}

std::string report_path(const std::string& model_out) {
  return fs::path(model_out).replace_extension(".json").string();
}

void add_common_flags(CLI::App& command, LearnFlags& flags, const std::string& default_out) {
  command.add_option("out_dir", flags.run, "Output folder of `varen register`")->required();
  command.add_option("--out", flags.out, "Learned model archive (.npz); the JSON report is written beside it")
      ->default_str("OUT_DIR/" + default_out);
  command.add_option("--model", flags.model_path,
                     "Model the run registered with (default: summary.json's model when it exists, else the default "
                     "horse)");
  command.add_option("--holdout-horse", flags.holdout_horses, "A horse never trained on (repeatable): out-shape data");
}

learning::HoldoutOptions holdout_of(const LearnFlags& flags) {
  learning::HoldoutOptions holdout;
  holdout.every_kth_frame = flags.holdout_every;
  holdout.horses = flags.holdout_horses;
  return holdout;
}

void write_report(const std::string& path, const nlohmann::json& report) {
  write_file_atomically(path, report.dump(2) + "\n");
}

void run_learn_shape(const LearnFlags& flags) {
  const tools::BatchOutputs outputs = tools::read_batch_outputs(flags.run);
  const model::BodyModel base = model::load_model(run_model_path(outputs, flags.model_path));
  const learning::ShapeLearningOptions options = learning::read_shape_learning_config(
      flags.config.empty() ? learning::default_shape_learning_config_path() : flags.config);
  const learning::HoldoutOptions holdout = holdout_of(flags);
  const std::vector<learning::RestPrototype> prototypes = learning::read_rest_prototypes(outputs, base, holdout);
  const learning::ShapeLearningResult result = learning::learn_shape_space(base, prototypes, options);
  const std::string out = flags.out.empty() ? (fs::path(flags.run) / "learned-shape.npz").string() : flags.out;
  const nlohmann::json report = learning::shape_learning_json(result, prototypes, holdout, flags.run, out);
  model::save_model_npz(result.model, out);
  write_report(report_path(out), report);

  std::printf("%zu prototypes, %d PCA components + %zu limb-scaling directions\n", prototypes.size(),
              result.space.num_components(), options.limb_scaling.size());
  double cumulative = 0.0;
  for (int k = 0; k < result.space.num_components(); ++k) {
    cumulative += result.space.explained_variance_ratio[k];
    std::printf("  pca%d: %.1f %% of the variance (cumulative %.1f %%), sd %.1f mm\n", k,
                100.0 * result.space.explained_variance_ratio[k], 100.0 * cumulative,
                1e3 * result.space.standard_deviations[k]);
  }
  if (!result.leave_one_out.empty()) {
    std::printf("leave-one-out reconstruction (mean / max per-vertex distance):\n");
    for (const learning::LeaveOneOutError& error : result.leave_one_out)
      std::printf("  %s: %.2f / %.2f mm (%d components)\n", error.horse.c_str(), error.mean_mm, error.max_mm,
                  error.pca_components);
    std::printf("  mean: %.2f mm\n", report["leave_one_out_mean_mm"].get<double>());
  }
  std::cout << "wrote " << out << " and " << report_path(out) << "\n";
}

void run_learn_deformations(const LearnFlags& flags) {
  const model::Stopwatch stopwatch;
  learning::DeformationLearningOptions options;
  options.kind = usage_checked([&] { return learning::parse_deformer_kind(flags.kind); });
  if (flags.holdout_every < 0) throw UsageError("--holdout-every: expected a count >= 0");
  options.holdout = holdout_of(flags);
  learning::read_deformation_learning_config(
      flags.config.empty() ? learning::default_deformation_learning_config_path() : flags.config, options);
  const tools::BatchOutputs outputs = tools::read_batch_outputs(flags.run);
  const model::BodyModel run_model = model::load_model(run_model_path(outputs, flags.model_path));
  const learning::DeformationLearningResult result = learning::learn_deformations(outputs, run_model, options);
  const std::string out =
      flags.out.empty()
          ? (fs::path(flags.run) / ("learned-" + learning::deformer_kind_name(options.kind) + ".npz")).string()
          : flags.out;
  const nlohmann::json report =
      learning::deformation_learning_json(result, options, flags.run, out, stopwatch.seconds());
  model::save_model_npz(result.model, out);
  write_report(report_path(out), report);

  std::printf("%s: %d training frames, rest-pose offsets RMS %.2f mm, residual %.2f mm\n",
              learning::deformer_kind_name(options.kind).c_str(), result.training_frames, result.training_target_rms_mm,
              result.training_rms_mm);
  for (const char* set : {"in_shape", "out_shape"}) {
    const nlohmann::json& group = report[set];
    if (group["frames"].get<int>() == 0) continue;
    std::printf("held out (%s): %d frames, offsets RMS %.2f mm, residual %.2f mm\n", set, group["frames"].get<int>(),
                group["target_rms_mm"].get<double>(), group["residual_rms_mm"].get<double>());
  }
  std::printf("%.1f s\n", stopwatch.seconds());
  std::cout << "wrote " << out << " and " << report_path(out) << "\n";
}

}  // namespace

void add_learn_command(CLI::App& app) {
  CLI::App* learn = app.add_subcommand("learn", "Learn a model from the registrations of a `varen register` run");
  learn->require_subcommand(1);

  auto shape_flags = std::make_shared<LearnFlags>();
  CLI::App* shape = learn->add_subcommand(
      "shape", "Mean template, PCA shape space and limb-scaling directions from the run's registered prototypes");
  add_common_flags(*shape, *shape_flags, "learned-shape.npz");
  shape->add_option("--config", shape_flags->config, "Shape learning JSON (default: share/configs/learn_shape.json)");
  shape->callback([shape_flags] { run_learn_shape(*shape_flags); });

  auto deformation_flags = std::make_shared<LearnFlags>();
  CLI::App* deformations = learn->add_subcommand(
      "deformations", "A pose-dependent deformer (muscles or SMPL pose blend shapes) from the run's tracked frames");
  add_common_flags(*deformations, *deformation_flags, "learned-<kind>.npz");
  deformations->add_option("--kind", deformation_flags->kind, "muscles or pose-blend-shapes")->capture_default_str();
  deformations
      ->add_option("--holdout-every", deformation_flags->holdout_every,
                   "Hold out every k-th frame of each sequence (0: none): in-shape test data")
      ->capture_default_str();
  deformations->add_option("--config", deformation_flags->config,
                           "Learner weights JSON (default: share/configs/learn_deformations.json)");
  deformations->callback([deformation_flags] { run_learn_deformations(*deformation_flags); });
}

}  // namespace varen::cli

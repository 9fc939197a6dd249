// `varen learn shape OUT`, `varen learn deformations OUT --kind K` and `varen learn evaluate OUT`:
// a model learned from the registrations of a `varen register` run (learning/): the prototypes'
// shape space, and the tracked frames' pose-dependent deformer, each a model archive that every
// --model loads with a JSON report beside it; and the comparison of deformers on the held-out
// frames, as Markdown and JSON (docs/FORMATS.md "Learned models").

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "varen/learning/deformation_learning.h"
#include "varen/learning/deformer_evaluation.h"
#include "varen/learning/learning_report.h"
#include "varen/learning/shape_learning.h"
#include "varen/learning/training_set.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/model_files.h"
#include "varen/model/stopwatch.h"
#include "varen/tools/batch/run_outputs.h"
#include "varen/tools/evaluation/evaluation_subset.h"
#include "varen/tools/render/png.h"
#include "varen/tools/report/learning_figure.h"

namespace varen::cli {
namespace {

namespace fs = std::filesystem;

struct LearnFlags {
  std::string run, out, model_path, config, kind = "muscles";
  int holdout_every = 0;
  int threads = 0;
  std::vector<std::string> holdout_horses;
  std::vector<std::string> rows;  // NAME=MODEL of `learn evaluate`.
  std::string compare = "star,muscles";
  std::string reference_model;
  std::string ground_truth;
  std::vector<std::string> figure_frames;  // HORSE/SEQUENCE/FRAME of `learn evaluate`'s figures.
  double figure_clip_mm = 40.0;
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
    std::printf("  pca%d: %.1f %% of the variance (cumulative %.1f %%), one sd moves the vertices by %.1f mm RMS\n", k,
                100.0 * result.space.explained_variance_ratio[k], 100.0 * cumulative,
                report["component_rms_mm"][k].get<double>());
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

// The rows of `learn evaluate`: the baseline, then --row NAME=MODEL in order, or without any the
// archives `learn deformations` writes by default that exist in the run folder.
std::vector<learning::DeformerRow> evaluation_rows(const LearnFlags& flags, const model::BodyModel& run_model,
                                                   const std::string& run_model_file) {
  std::vector<learning::DeformerRow> rows;
  rows.push_back({"baseline", run_model_file, run_model, model::PoseCorrectives::None});
  std::vector<std::pair<std::string, std::string>> named;
  for (const std::string& row : flags.rows) {
    const size_t equals = row.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == row.size())
      throw UsageError("--row: expected NAME=MODEL, got '" + row + "'");
    named.emplace_back(row.substr(0, equals), row.substr(equals + 1));
  }
  if (named.empty()) {
    for (const auto& [name, kind] : {std::make_pair("smpl", "pose-blend-shapes"), std::make_pair("star", "star"),
                                     std::make_pair("muscles", "muscles")}) {
      const fs::path path = fs::path(flags.run) / (std::string("learned-") + kind + ".npz");
      if (fs::exists(path)) named.emplace_back(name, path.string());
    }
  }
  for (const auto& [name, path] : named)
    rows.push_back({name, path, model::load_model(model::resolve_model_path(path)), model::PoseCorrectives::Auto});
  return rows;
}

// The figures of `frames` (report/learning_figure.h), drawn but not yet written: each PNG's path
// (`out`-in_shape.png, -out_shape.png) and image, their entries for the JSON (FORMATS.md "Learned
// models") and a paragraph each for the Markdown.
struct EvaluationFigures {
  std::vector<std::pair<std::string, tools::RgbImage>> images;
  nlohmann::json entries = nlohmann::json::array();
  std::string markdown;
};

EvaluationFigures draw_evaluation_figures(const tools::BatchOutputs& outputs, const model::BodyModel& run_model,
                                          const std::vector<learning::DeformerRow>& rows,
                                          const std::vector<learning::TrackedFrame>& frames, const std::string& out,
                                          const tools::LearningFigureOptions& options) {
  EvaluationFigures figures;
  std::vector<std::string> names;
  std::string listed;
  for (const learning::DeformerRow& row : rows) {
    names.push_back(row.name);
    listed += (listed.empty() ? "" : ", ") + row.name;
  }
  for (const learning::TrackedFrame& frame : frames) {
    const std::string set = frame.role == learning::FrameRole::HeldOutHorse ? "out_shape" : "in_shape";
    const tools::LearningFigure figure = tools::learning_figure(
        learning::pose_rows(frame, run_model, rows,
                            learning::read_horse_personal_shape(outputs, frame.horse, run_model)),
        rows, options);
    const std::string path = out + "-" + set + ".png", file = fs::path(path).filename().string();
    figures.images.emplace_back(path, figure.image);
    figures.entries.push_back(
        {{"set", set},
         {"file", file},
         {"horse", frame.horse},
         {"sequence", frame.sequence},
         {"frame", frame.frame},
         {"rows", names},
         {"coloured_row", figure.coloured_row.empty() ? nlohmann::json(nullptr) : nlohmann::json(figure.coloured_row)},
         {"clip_mm", options.clip_mm}});
    figures.markdown += "Figure `" + file + "` (" + set + ", frame " + frame.horse + "/" + frame.sequence + "/" +
                        frame.frame + "): the scan" +
                        (figure.coloured_row.empty()
                             ? std::string()
                             : ", " + figure.coloured_row + " by body part and by the part driving each muscle") +
                        "; then per row (" + listed +
                        ") its mesh and its mesh-to-scan heat maps, side and three-quarter.\n\n";
  }
  return figures;
}

void run_learn_evaluate(const LearnFlags& flags) {
  if (!(flags.figure_clip_mm > 0.0)) throw UsageError("--figure-clip-mm: expected a distance > 0 (mm)");
  learning::DeformerEvaluationOptions options;
  if (flags.holdout_every < 0) throw UsageError("--holdout-every: expected a count >= 0");
  options.holdout = holdout_of(flags);
  const size_t comma = flags.compare.find(',');
  if (comma == std::string::npos) throw UsageError("--compare: expected A,B, got '" + flags.compare + "'");
  options.compared_a = flags.compare.substr(0, comma);
  options.compared_b = flags.compare.substr(comma + 1);
  options.threads = resolve_threads(flags.threads);
  if (!flags.reference_model.empty())
    options.reference = model::load_model(model::resolve_model_path(flags.reference_model));
  options.ground_truth_dir = flags.ground_truth;
  const tools::BatchOutputs outputs = tools::read_batch_outputs(flags.run);
  const std::string run_model_file = run_model_path(outputs, flags.model_path);
  const model::BodyModel run_model = model::load_model(run_model_file);
  const std::vector<learning::DeformerRow> rows = evaluation_rows(flags, run_model, run_model_file);
  const tools::EvaluationConfig subset =
      tools::read_evaluation_config(flags.config.empty() ? tools::default_evaluation_config_path() : flags.config);
  const std::vector<learning::TrackedFrame> figure_frames =
      tools::learning_figure_frames(outputs, options.holdout, run_model, flags.figure_frames);
  const learning::DeformerEvaluationResult result =
      learning::evaluate_deformers(outputs, run_model, rows, subset, options);
  const std::string out = flags.out.empty() ? (fs::path(flags.run) / "learn-evaluation").string() : flags.out;
  tools::LearningFigureOptions figure_options;
  figure_options.clip_mm = flags.figure_clip_mm;
  const EvaluationFigures figures =
      draw_evaluation_figures(outputs, run_model, rows, figure_frames, out, figure_options);
  nlohmann::json evaluation = learning::deformer_evaluation_json(result);
  evaluation["figures"] = figures.entries;
  const std::string markdown = learning::deformer_evaluation_markdown(result) + figures.markdown;
  for (const auto& [path, image] : figures.images) tools::write_png(path, image);
  write_file_atomically(out + ".md", markdown);
  write_report(out + ".json", evaluation);
  std::cout << markdown << "wrote " << out << ".md and " << out << ".json";
  for (const auto& [path, image] : figures.images) std::cout << ", " << fs::path(path).filename().string();
  std::cout << "\n";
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
      "deformations",
      "A pose-dependent deformer (muscles, SMPL pose blend shapes or STAR) from the run's tracked frames");
  add_common_flags(*deformations, *deformation_flags, "learned-<kind>.npz");
  deformations->add_option("--kind", deformation_flags->kind, "muscles, pose-blend-shapes or star")
      ->capture_default_str();
  deformations
      ->add_option("--holdout-every", deformation_flags->holdout_every,
                   "Hold out every k-th frame of each sequence (0: none): in-shape test data")
      ->capture_default_str();
  deformations->add_option("--config", deformation_flags->config,
                           "Learner weights JSON (default: share/configs/learn_deformations.json)");
  deformations->callback([deformation_flags] { run_learn_deformations(*deformation_flags); });

  auto evaluate_flags = std::make_shared<LearnFlags>();
  CLI::App* evaluate = learn->add_subcommand(
      "evaluate",
      "The paper's Tables 1 and 2 on the held-out frames: Chamfer and mesh-to-scan of the baseline and each learned "
      "deformer, in-shape and out-shape, with a Wilcoxon signed-rank test");
  evaluate->add_option("out_dir", evaluate_flags->run, "Output folder of `varen register`")->required();
  evaluate->add_option("--row", evaluate_flags->rows,
                       "NAME=MODEL, a row after the baseline (repeatable, in order; default: smpl, star and muscles "
                       "from OUT_DIR/learned-pose-blend-shapes.npz, learned-star.npz and learned-muscles.npz when "
                       "they exist)");
  evaluate
      ->add_option("--holdout-every", evaluate_flags->holdout_every,
                   "Every k-th frame of each sequence held out when the rows were learned")
      ->capture_default_str();
  evaluate->add_option("--holdout-horse", evaluate_flags->holdout_horses,
                       "A horse held out when the rows were learned (repeatable)");
  evaluate->add_option("--compare", evaluate_flags->compare, "The two rows of the Wilcoxon test, A,B")
      ->capture_default_str();
  evaluate->add_option("--config", evaluate_flags->config,
                       "Evaluation subset JSON (default: share/configs/evaluation.json)");
  evaluate
      ->add_option("--out", evaluate_flags->out,
                   "Output path without extension: writes .md, .json and each test set's figure, "
                   "-in_shape.png and -out_shape.png")
      ->default_str("OUT_DIR/learn-evaluation");
  evaluate->add_option("--reference-model", evaluate_flags->reference_model,
                       "The model the data was made with (the simulator's): adds each row's rest-pose offsets "
                       "against its");
  evaluate->add_option("--ground-truth", evaluate_flags->ground_truth,
                       "The simulator's ground-truth folder (DATASET/ground-truth): adds each row's distance to the "
                       "true surface, both ways (a .params.json truth is posed by --reference-model)");
  evaluate->add_option("--model", evaluate_flags->model_path,
                       "Model the run registered with (default: summary.json's model when it exists, else the default "
                       "horse)");
  evaluate->add_option("--figure-frame", evaluate_flags->figure_frames,
                       "HORSE/SEQUENCE/FRAME: the held-out frame of its test set's figure (repeatable; default: "
                       "each set's frame farthest from the rest pose)");
  evaluate
      ->add_option("--figure-clip-mm", evaluate_flags->figure_clip_mm,
                   "Mesh-to-scan distance of the figures' top heat-map colour, mm")
      ->capture_default_str();
  add_threads_flag(*evaluate, evaluate_flags->threads);
  evaluate->callback([evaluate_flags] { run_learn_evaluate(*evaluate_flags); });
}

}  // namespace varen::cli

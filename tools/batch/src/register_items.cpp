#include "register_items.h"

#include <time.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>

#include "varen/cleaning/box_postclean.h"
#include "varen/cleaning/clean_report.h"
#include "varen/cleaning/clean_scan.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/cleaning/point_selection.h"
#include "varen/cleaning/postclean_report.h"
#include "varen/cleaning/resampling.h"
#include "varen/model/error.h"
#include "varen/model/evaluate.h"
#include "varen/model/io/model_preparation.h"
#include "varen/model/io/params_io.h"
#include "varen/model/personal_shape.h"
#include "varen/model/stopwatch.h"
#include "varen/registration/fit_acceptance.h"
#include "varen/registration/fit_io.h"
#include "varen/registration/frame_quality.h"
#include "varen/registration/landmark_placement.h"
#include "varen/registration/landmarks.h"
#include "varen/registration/personal_shape_fit.h"
#include "varen/registration/prototype_fit.h"
#include "varen/registration/refine.h"
#include "varen/registration/refine_io.h"
#include "varen/registration/tracking.h"
#include "varen/tools/batch/export_screening.h"
#include "varen/tools/batch/run_lock.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

double process_cpu_seconds() {
  timespec now{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// Wall and process CPU seconds of the phases of one item (metrics.json "timings" and
// "cpu_timings"). Process CPU counts every thread of the process: exact for the item when it is
// the only one running (--jobs 1), an upper bound when other jobs run at the same time.
class PhaseClock {
 public:
  PhaseClock() : cpu_started_(process_cpu_seconds()) { start(); }
  void start() {
    step_ = model::Stopwatch();
    cpu_step_ = process_cpu_seconds();
  }
  void stop(const char* phase) {
    wall_[phase] = step_.seconds();
    cpu_[phase] = process_cpu_seconds() - cpu_step_;
  }
  // Writes both with their "total" into `metrics`.
  void write(nlohmann::json& metrics) {
    wall_["total"] = started_.seconds();
    cpu_["total"] = process_cpu_seconds() - cpu_started_;
    metrics["timings"] = wall_;
    metrics["cpu_timings"] = cpu_;
  }

 private:
  model::Stopwatch started_, step_;
  double cpu_started_, cpu_step_;
  nlohmann::json wall_ = nlohmann::json::object(), cpu_ = nlohmann::json::object();
};

// What a fit of one cleaned scan returns to register_scan: the result and how it was started.
struct FitAttempt {
  registration::FitResult result;
  std::string initialisation;
};
using FitStep = std::function<FitAttempt(const model::PointCloud&)>;

// What register_scan does after the fit: nothing (a prototype without personal shape), refine
// the fit (a tracked frame), or refine it into the horse's personal shape (a prototype whose model
// fit is farther than RegisterConfig::personal_shape_above_mm from its scan; else nothing).
struct AfterFit {
  const registration::RefineOptions* refine = nullptr;
  bool personal_shape = false;
};

struct ItemResult {
  bool ok = false;
  std::string reason;
  model::Params params;
  Eigen::MatrixX3d personal_shape;  // V x 3 when a personal shape was made, else empty.
  double scan_to_mesh_mm = std::numeric_limits<double>::quiet_NaN();
  nlohmann::json metrics;
};

struct PostcleanedScan {
  // config.scan_points points, or every point kept when the post-cleaning kept fewer.
  model::PointCloud cloud;
  nlohmann::json report;
  std::string flag_reason;     // Non-empty: a point inside the boxes lies far from the registered mesh.
  std::string too_few_reason;  // Non-empty: fewer points kept than scan_points.
};

// The boxes around the registered parts (cleaning/box_postclean.h; `registered` V x 3 in the
// model's vertex order) applied to the horse points the cleaning kept before its resampling, then
// the even resampling to scan_points again, so the exported scan is both post-cleaned and of the
// fixed size training wants. Fewer points than that (a registration whose boxes miss much of
// the horse) are kept as they are and reported, not failed: the frame's fit and metrics stand,
// only its export row cannot be filled.
PostcleanedScan postclean(const BatchContext& context, const std::string& scan_path, const model::PointCloud& raw,
                          const cleaning::CleanResult& clean, const Eigen::MatrixX3d& registered) {
  std::vector<int> horse_indices;
  for (size_t i = 0; i < clean.fate.size(); ++i)
    if (clean.fate[i] == cleaning::PointFate::Kept) horse_indices.push_back(static_cast<int>(i));
  const model::PointCloud horse = cleaning::select_points(raw, horse_indices);
  model::TriangleMesh registration;
  registration.vertices = registered;
  registration.faces = context.model.faces;
  cleaning::PostcleanOptions options = context.steps.postclean;
  options.source = scan_path;
  options.registration_source = scan_path + " (registration)";
  const cleaning::PostcleanResult result = cleaning::postclean_scan(horse, registration, context.model, options);
  const model::PointCloud kept = cleaning::select_points(horse, result.kept);
  PostcleanedScan out;
  out.report = cleaning::postclean_report(result, options);
  if (result.flagged) out.flag_reason = result.flag_reason;
  if (static_cast<int>(kept.size()) < context.config.scan_points) {
    out.cloud = kept;
    out.too_few_reason = "post-cleaning kept " + std::to_string(kept.size()) + " of the cleaning's " +
                         std::to_string(horse.size()) + " horse points, fewer than scan_points " +
                         std::to_string(context.config.scan_points) + ": scan.ply holds them all";
    return out;
  }
  cleaning::ResampleOptions resample;
  resample.points = context.config.scan_points;
  resample.seed = context.config.clean_seed;
  out.cloud = cleaning::select_points(kept, cleaning::resample_evenly(kept, resample).kept);
  return out;
}

// The fit_misses_scan flag's reason when the model fit leaves too much of the cleaned scan
// unreached (export_screening.h), else empty.
std::string fit_misses_reason(const FitReach& reach, const ExportScreening& screening, const std::string& source) {
  if (!(reach.far_fraction > screening.max_far_fraction)) return "";
  char text[240];
  std::snprintf(text, sizeof text,
                "%.1f%% of the cleaned scan's %d points lie over %.0f mm from the model fit, more than "
                "max_far_fraction %.1f%% (%s)",
                100.0 * reach.far_fraction, reach.points, 1e3 * reach.far_point_distance,
                100.0 * screening.max_far_fraction, source.c_str());
  return text;
}

// Read, clean, fit, check (against the acceptance of `schedule`, the one `fit` runs), refine (per
// `after`), post-clean and write one scan into `dir`, with `inputs` in its metrics; failures are
// recorded there, not thrown.
ItemResult register_scan(const BatchContext& context, const std::string& scan_path, const std::string& item,
                         const std::string& dir, const ItemInputs& inputs, int landmark_count,
                         const registration::Schedule& schedule, const AfterFit& after, const FitStep& fit) {
  ItemResult out;
  out.metrics = {{"item", item},
                 {"scan", scan_path},
                 {"status", "failed"},
                 {"reason", ""},
                 {"flags", nlohmann::json::array()},
                 {"run", fingerprint_json(context.fingerprint)},
                 {"inputs", item_inputs_json(inputs)},
                 {"landmarks", landmark_count}};
  PhaseClock clock;
  try {
    const model::PointCloud raw = cleaning::read_point_cloud(scan_path, context.options.units);
    clock.stop("read");
    if (raw.empty()) throw file_error(scan_path, "the scan has no points");
    clock.start();
    cleaning::CleanOptions clean_options = context.steps.clean;
    clean_options.source = scan_path;
    clean_options.units = context.options.units;
    const cleaning::CleanResult clean = cleaning::clean_scan(raw, clean_options);
    clock.stop("clean");
    out.metrics["clean"] = cleaning::clean_report(clean);
    const bool short_scan = static_cast<int>(clean.cloud.size()) < context.config.scan_points;
    if (short_scan)
      out.metrics["flags"].push_back(
          {{"name", kTooFewPointsFlag},
           {"reason", "the cleaning kept " + std::to_string(clean.cloud.size()) +
                          " horse points, fewer than scan_points " + std::to_string(context.config.scan_points) +
                          ": cleaned.ply and scan.ply hold them all"}});
    clock.start();
    const FitAttempt attempt = fit(clean.cloud);
    clock.stop("fit");
    out.metrics["initialisation"] = attempt.initialisation;
    out.metrics["fit"] = registration::fit_metrics_json(attempt.result);
    const double scan_to_mesh = attempt.result.metrics.scan_to_mesh.mean;
    const std::string rejection =
        registration::fit_rejection(attempt.result, schedule.acceptance, schedule.source);
    if (!rejection.empty()) throw Error("diverged: " + rejection);
    Eigen::MatrixX3d registered = model::evaluate(context.model, attempt.result.params).vertices;
    // The exported params are the model fit's: judge what it reaches of the cleaned scan.
    const FitReach reach = fit_reach(registered, context.model.faces, clean.cloud,
                                     context.config.screening.far_point_distance, context.steps.postclean.threads);
    out.metrics["fit_reach"] = fit_reach_json(reach);
    const std::string misses = fit_misses_reason(reach, context.config.screening, context.config.source);
    if (!misses.empty()) out.metrics["flags"].push_back({{"name", kFitMissesScanFlag}, {"reason", misses}});
    std::optional<Eigen::MatrixX3d> refined;
    // A prototype the shape space reaches keeps the model's shape: a personal shape would only
    // bake the fit's small pose errors into the surface.
    const bool personal_shape = after.personal_shape && scan_to_mesh > context.config.personal_shape_above_mm;
    const bool refine = after.refine != nullptr && (personal_shape || !after.personal_shape);
    if (refine) {
      clock.start();
      registration::RefineResult refinement;
      if (personal_shape) {
        registration::PersonalShapeResult personal =
            registration::fit_personal_shape(context.model, attempt.result.params, clean.cloud, *after.refine);
        refinement = std::move(personal.refinement);
        out.personal_shape = std::move(personal.displacements);
        out.metrics["personal_shape"] = {
            {"displacement_mm", registration::distance_stats_json(registration::displacement_stats_mm(out.personal_shape))}};
      } else {
        refinement = registration::refine_registration(context.model, attempt.result.params, clean.cloud, *after.refine);
      }
      const registration::FrameQuality quality =
          registration::assess_frame_quality(context.model, refinement.vertices, clean.cloud, context.config.quality);
      clock.stop("refine");
      out.metrics["refine"] = registration::refine_metrics_json(refinement, &quality);
      for (const registration::QualityFlag& flag : quality.flags)
        out.metrics["flags"].push_back({{"name", flag.code}, {"reason", flag.reason}});
      refined = refinement.vertices;
      registered = refinement.vertices;
    }
    clock.start();
    const PostcleanedScan post = postclean(context, scan_path, raw, clean, registered);
    clock.stop("postclean");
    out.metrics["postclean"] = post.report;
    if (!post.flag_reason.empty())
      out.metrics["flags"].push_back({{"name", "scan_far_from_mesh"}, {"reason", post.flag_reason}});
    if (!post.too_few_reason.empty() && !short_scan)
      out.metrics["flags"].push_back({{"name", kTooFewPointsFlag}, {"reason", post.too_few_reason}});
    out.ok = true;
    out.params = attempt.result.params;
    out.scan_to_mesh_mm = scan_to_mesh;
    out.metrics["status"] = "ok";
    clock.start();
    write_item_files(dir, context.model, out.params, post.cloud, clean.cloud, refined ? &*refined : nullptr,
                     personal_shape ? &out.personal_shape : nullptr);
    clock.stop("write");
    clock.write(out.metrics);
    write_item_metrics(dir, out.metrics);
  } catch (const std::exception& error) {
    out.ok = false;
    out.reason = error.what();
    out.metrics["status"] = "failed";
    out.metrics["reason"] = out.reason;
    clock.write(out.metrics);
    write_item_failure(dir, out.metrics);
  }
  return out;
}

ProgressEvent event_of(const std::string& item, const ItemResult& result, double seconds) {
  return {item, result.ok ? "ok" : "failed", result.reason, result.ok ? result.scan_to_mesh_mm : -1.0, seconds};
}

ProgressEvent resumed_event(const std::string& item, const ItemOutputs& outputs) {
  const nlohmann::json& fit = outputs.metrics.value("fit", nlohmann::json::object());
  const double distance = fit.contains("scan_to_mesh_mm") ? fit["scan_to_mesh_mm"].value("mean", -1.0) : -1.0;
  return {item, "skipped", "", distance, 0.0};
}

double metric(const nlohmann::json& metrics, const char* side, const char* statistic) {
  const nlohmann::json fit = metrics.value("fit", nlohmann::json::object());
  if (!fit.contains(side) || !fit[side].contains(statistic)) return std::numeric_limits<double>::quiet_NaN();
  return fit[side][statistic].get<double>();
}

SummaryRow summary_row(const std::string& frame, const nlohmann::json& metrics) {
  SummaryRow row;
  row.frame = frame;
  row.status = metrics.value("status", "failed");
  row.reason = metrics.value("reason", "");
  for (const nlohmann::json& flag : metrics.value("flags", nlohmann::json::array()))
    row.flags.push_back(flag.value("name", ""));
  // A frame that failed after its fit (diverged, or its files could not be written) still has
  // "fit" metrics; its row shows no distances, since it has no registration to measure.
  if (row.status == "ok") {
    row.scan_to_mesh_mean = metric(metrics, "scan_to_mesh_mm", "mean");
    row.scan_to_mesh_p95 = metric(metrics, "scan_to_mesh_mm", "p95");
    row.mesh_to_scan_mean = metric(metrics, "mesh_to_scan_mm", "mean");
    row.mesh_to_scan_p95 = metric(metrics, "mesh_to_scan_mm", "p95");
  }
  const nlohmann::json timings = metrics.value("timings", nlohmann::json::object());
  row.seconds = timings.value("total", std::numeric_limits<double>::quiet_NaN());
  return row;
}

// summary.csv and alignments.npz from the frames' files, so a resumed run writes the same.
void write_sequence_outputs(const BatchContext& context, const std::string& seq_dir,
                            const std::vector<std::pair<std::string, nlohmann::json>>& frames,
                            const Eigen::MatrixX3d* personal_shape, SequenceOutcome& outcome) {
  std::error_code error;
  fs::create_directories(seq_dir, error);
  if (error) throw file_error(seq_dir, "cannot create the output folder: " + error.message());
  std::vector<SummaryRow> rows;
  std::vector<ExportFrame> exported;
  for (const auto& [name, metrics] : frames) {
    SummaryRow row = summary_row(name, metrics);
    if (row.status == "ok") row.withheld = withhold_reasons(row.flags, context.config.screening);
    if (row.status == "ok" && !row.withheld.empty()) {
      ++outcome.frames_withheld;
      for (const std::string& reason : row.withheld) ++outcome.withheld_by_flag[reason];
    }
    if (row.status == "ok" && row.withheld.empty()) {
      const fs::path dir = fs::path(seq_dir) / name;
      ExportFrame frame;
      frame.name = name;
      frame.params = model::read_params((dir / "params.json").string(), context.model);
      frame.scan_points =
          cleaning::read_point_cloud((dir / "scan.ply").string(), model::Units::Metres).points.cast<float>();
      frame.flags = row.flags;
      exported.push_back(std::move(frame));
      row.exported = true;
    }
    rows.push_back(std::move(row));
  }
  write_sequence_summary_csv((fs::path(seq_dir) / "summary.csv").string(), rows);
  if (personal_shape != nullptr)
    model::write_landmark_definitions((fs::path(seq_dir) / "landmark_definitions.json").string(), context.model);
  write_alignments_npz((fs::path(seq_dir) / "alignments.npz").string(), exported, context.config.scan_points,
                       context.model, personal_shape);
  outcome.frames_exported = static_cast<int>(exported.size());
}

// Moves each landmark the prototype annotates to the vertex of the personal shape's prototype
// fit nearest its annotation (registration/landmark_placement.h); reach 0 keeps the model's.
void place_personal_landmarks(model::BodyModel& personal, const PrototypeOutcome& prototype, double reach_mm,
                              model::PoseCorrectives correctives) {
  if (reach_mm <= 0.0 || prototype.landmarks.empty()) return;
  model::EvaluateOptions evaluation;
  evaluation.correctives = correctives;
  const Eigen::MatrixX3d fitted = model::evaluate(personal, prototype.params, evaluation).vertices;
  registration::LandmarkPlacementOptions options;
  options.max_annotation_distance_mm = reach_mm;
  personal.landmarks = registration::placed_landmark_vertices(personal, fitted, prototype.landmarks, options);
}

}  // namespace

StepOptions step_options(const RegisterConfig& config, int threads_per_job) {
  StepOptions steps;
  steps.clean.resample.points = config.scan_points;
  steps.clean.resample.seed = config.clean_seed;
  // A scan whose horse is a few points short is registered and flagged too_few_points.
  steps.clean.resample.allow_fewer = true;
  steps.refine = config.refine;
  if (config.personal_shape) steps.personal_shape = *config.personal_shape;
  steps.postclean = config.postclean;
  steps.clean.threads = steps.fit.threads = steps.refine.threads = steps.personal_shape.threads =
      steps.postclean.threads = threads_per_job;
  return steps;
}

void PhaseTimes::add(const nlohmann::json& metrics) {
  ++items;
  for (const auto& [key, sums] :
       {std::pair<const char*, std::map<std::string, double>*>{"timings", &seconds}, {"cpu_timings", &cpu_seconds}}) {
    if (!metrics.contains(key)) continue;
    for (const auto& [phase, value] : metrics[key].items())
      if (value.is_number()) (*sums)[phase] += value.get<double>();
  }
}

void PhaseTimes::add(const PhaseTimes& other) {
  items += other.items;
  for (const auto& [phase, value] : other.seconds) seconds[phase] += value;
  for (const auto& [phase, value] : other.cpu_seconds) cpu_seconds[phase] += value;
}

PhaseTimes PhaseTimes::from_json(const nlohmann::json& phases) {
  PhaseTimes times;
  times.items = phases.at("items").get<int>();
  times.seconds = phases.at("seconds").get<std::map<std::string, double>>();
  times.cpu_seconds = phases.at("cpu_seconds").get<std::map<std::string, double>>();
  return times;
}

nlohmann::json PhaseTimes::to_json() const {
  const auto sums = [](const std::map<std::string, double>& values) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [phase, value] : values) out[phase] = value;
    return out;
  };
  const auto per_item = [&](const std::map<std::string, double>& values) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [phase, value] : values) out[phase] = value / items;
    return out;
  };
  return {{"items", items},
          {"seconds", sums(seconds)},
          {"seconds_per_item", per_item(seconds)},
          {"cpu_seconds", sums(cpu_seconds)},
          {"cpu_seconds_per_item", per_item(cpu_seconds)}};
}

PrototypeOutcome run_prototype(const BatchContext& context, const DatasetHorse& horse, PrototypeTurn turn) {
  const std::string item = horse.name + "/prototype";
  const std::string dir = (fs::path(context.out_dir) / horse.name / "prototype").string();
  PrototypeOutcome outcome;
  const model::Stopwatch started;
  // Shards of one run share the horse's prototype: one fits it, the others read it back.
  const std::string lock_path = prototype_lock_path(context.out_dir, horse.name);
  const LockHolder self = this_process("varen register, " + item);
  WaitedLock lock;
  if (turn == PrototypeTurn::IfFree) {
    LockAttempt attempt = try_take_lock(lock_path, self);
    if (!attempt.lock) {
      outcome.busy = true;
      return outcome;
    }
    lock.lock = std::move(attempt.lock);
    lock.broken = attempt.broken;
  } else {
    lock = wait_for_lock(lock_path, self, {}, [&](const LockHolder& holder) {
      context.progress.note(item + ": waiting for " + holder.describe());
    });
  }
  if (!lock.broken.empty()) context.progress.note(item + ": broke the stale lock of " + lock.broken);
  const bool written_by_another = turn == PrototypeTurn::AfterOthers;
  if (horse.prototype_scan.empty()) {
    outcome.reason = "no prototype scan in " + horse.name + "/prototype/";
    write_item_failure(dir, {{"item", item},
                             {"status", "failed"},
                             {"reason", outcome.reason},
                             {"flags", nlohmann::json::array()},
                             {"run", fingerprint_json(context.fingerprint)}});
    context.progress.report({item, "failed", outcome.reason, -1.0, started.seconds()});
    return outcome;
  }
  registration::Landmarks landmarks;
  std::string landmark_error;
  try {
    if (!horse.prototype_landmarks.empty())
      landmarks = registration::read_landmarks(horse.prototype_landmarks, &context.model);
  } catch (const Error& error) {
    landmark_error = error.what();
  }
  ItemInputs inputs = item_inputs(context.dataset_root, context.out_dir, horse.prototype_scan, landmarks);
  if (!landmark_error.empty()) inputs.landmarks_crc32.clear();
  outcome.landmarks = landmarks;
  if (context.options.resume || written_by_another) {
    const ItemReuse reuse =
        read_reusable_item_outputs(dir, context.model, context.fingerprint, inputs, context.config.scan_points);
    if (reuse.outputs) {
      outcome.ok = outcome.resumed = true;
      outcome.params = reuse.outputs->params;
      outcome.personal_shape = reuse.outputs->personal_shape;
      context.progress.report(resumed_event(item, *reuse.outputs));
    } else if (reuse.reason != "missing") {
      outcome.recomputed = reuse.reason;
    }
  }
  if (!outcome.resumed) {
    AfterFit after;
    if (context.config.personal_shape) after = {&context.steps.personal_shape, true};
    const ItemResult result = register_scan(
        context, horse.prototype_scan, item, dir, inputs, static_cast<int>(landmarks.size()), context.config.prototype,
        after, [&](const model::PointCloud& scan) {
          if (!landmark_error.empty()) throw Error(landmark_error);
          return FitAttempt{
              registration::fit_prototype(context.model, scan, landmarks, context.config.prototype, context.steps.fit),
              landmarks.size() >= 3 ? "landmarks" : "principal_axes"};
        });
    context.progress.report(event_of(item, result, started.seconds()));
    outcome.times.add(result.metrics);
    outcome.ok = result.ok;
    outcome.params = result.params;
    if (result.ok && result.personal_shape.rows() > 0) outcome.personal_shape = result.personal_shape;
    outcome.reason = result.reason;
  }
  // Its frames record which prototype files they were tracked from; unreadable ones fail it.
  if (outcome.ok) {
    try {
      outcome.fingerprint = prototype_crc32(dir, outcome.personal_shape.has_value());
    } catch (const Error& error) {
      outcome.ok = false;
      outcome.reason = error.what();
    }
  }
  return outcome;
}

SequenceOutcome run_sequence(const BatchContext& run_context, const DatasetSequence& sequence,
                             const PrototypeOutcome& prototype) {
  // A horse with a personal shape is tracked, refined, post-cleaned and exported with it, and
  // with its landmarks where its prototype's annotations put them on it.
  std::optional<model::BodyModel> personal;
  std::string placement_error;
  if (prototype.personal_shape) {
    personal =
        model::with_personal_shape(run_context.model, *prototype.personal_shape, sequence.horse + " personal shape");
    try {
      place_personal_landmarks(*personal, prototype, run_context.config.personal_shape_landmark_reach_mm,
                               run_context.steps.fit.correctives);
    } catch (const Error& error) {
      placement_error = std::string("landmarks on the personal shape: ") + error.what();
    }
  }
  const BatchContext context{personal ? *personal : run_context.model,
                             run_context.config,
                             run_context.options,
                             run_context.out_dir,
                             run_context.dataset_root,
                             run_context.fingerprint,
                             run_context.steps,
                             run_context.progress};
  SequenceOutcome outcome;
  const std::string seq_dir = (fs::path(context.out_dir) / sequence.horse / "sequences" / sequence.name).string();
  std::string sequence_error;
  if (!prototype.ok) sequence_error = "no prototype for " + sequence.horse + ": " + prototype.reason;
  if (sequence_error.empty()) sequence_error = placement_error;
  std::map<std::string, registration::Landmarks> landmarks;
  if (sequence_error.empty() && !sequence.landmarks_path.empty()) {
    try {
      landmarks = registration::read_sequence_landmarks(sequence.landmarks_path, &context.model);
    } catch (const Error& error) {
      sequence_error = error.what();
    }
  }
  if (!sequence_error.empty()) outcome.failures.push_back({sequence.key(), sequence_error});

  std::vector<std::pair<std::string, nlohmann::json>> frames;
  registration::track_sequence(
      context.model, sequence.frames.size(), prototype.params, context.config.tracking, context.steps.fit,
      [&](const registration::SequenceFrame& tracked) -> std::optional<model::Params> {
        const DatasetFrame& frame = sequence.frames[tracked.index()];
        const std::string item = sequence.key() + "/" + frame.name;
        const std::string dir = (fs::path(seq_dir) / frame.name).string();
        if (!sequence_error.empty()) {
          const nlohmann::json metrics = {
              {"item", item}, {"status", "failed"}, {"reason", sequence_error}, {"flags", nlohmann::json::array()}};
          frames.emplace_back(frame.name, metrics);
          ++outcome.frames_failed;
          context.progress.report({item, "failed", sequence_error, -1.0, 0.0});
          return std::nullopt;
        }
        const auto marks = landmarks.find(frame.name);
        const registration::Landmarks frame_landmarks =
            marks == landmarks.end() ? registration::Landmarks{} : marks->second;
        ItemInputs inputs = item_inputs(context.dataset_root, context.out_dir, frame.path, frame_landmarks);
        inputs.prototype_crc32 = prototype.fingerprint;
        inputs.start_crc32 = start_crc32(tracked.start(), context.model, tracked.placed_rigidly());
        if (context.options.resume) {
          const ItemReuse reuse =
              read_reusable_item_outputs(dir, context.model, context.fingerprint, inputs, context.config.scan_points);
          if (reuse.outputs) {
            ++outcome.frames_ok;
            ++outcome.frames_resumed;
            frames.emplace_back(frame.name, reuse.outputs->metrics);
            context.progress.report(resumed_event(item, *reuse.outputs));
            return reuse.outputs->params;
          }
          if (reuse.reason != "missing") outcome.recomputed.push_back({item, reuse.reason});
        }
        const model::Stopwatch started;
        const ItemResult result =
            register_scan(context, frame.path, item, dir, inputs, static_cast<int>(frame_landmarks.size()),
                          context.config.tracking, AfterFit{&context.steps.refine, false},
                          [&](const model::PointCloud& scan) {
                            return FitAttempt{tracked.fit(scan, frame_landmarks),
                                              tracked.placed_rigidly() ? "placed_rigidly" : "previous_frame"};
                          });
        frames.emplace_back(frame.name, result.metrics);
        outcome.times.add(result.metrics);
        context.progress.report(event_of(item, result, started.seconds()));
        if (!result.ok) {
          ++outcome.frames_failed;
          outcome.failures.push_back({item, result.reason});
          return std::nullopt;
        }
        ++outcome.frames_ok;
        return result.params;
      });
  try {
    write_sequence_outputs(context, seq_dir, frames, prototype.personal_shape ? &*prototype.personal_shape : nullptr,
                           outcome);
  } catch (const Error& error) {
    outcome.failures.push_back({sequence.key(), std::string("sequence outputs: ") + error.what()});
  }
  return outcome;
}

}  // namespace varen::tools

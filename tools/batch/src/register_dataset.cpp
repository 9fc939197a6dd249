#include "varen/tools/batch/register_dataset.h"

#include <sys/resource.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "register_items.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/units.h"
#include "varen/model/parallel_for.h"
#include "varen/model/stopwatch.h"
#include "varen/model/version.h"
#include "varen/tools/batch/content_hash.h"
#include "varen/tools/batch/run_lock.h"
#include "varen/tools/batch/utc_time.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

// The process's peak resident memory so far, in MiB (Linux reports ru_maxrss in KiB).
double peak_memory_mb() {
  struct rusage usage {};
  if (::getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

nlohmann::json summary_json(const BatchSummary& summary, const BatchOptions& options, const RegisterConfig& config,
                            const RunFingerprint& fingerprint, const DatasetLayout& layout, const std::string& out_dir,
                            int threads, int threads_per_job, const std::string& started, double prototype_seconds,
                            double sequence_seconds, const PhaseTimes& prototype_phases,
                            const PhaseTimes& frame_phases) {
  nlohmann::json failures = nlohmann::json::array();
  for (const BatchFailure& failure : summary.failures)
    failures.push_back({{"item", failure.item}, {"reason", failure.reason}});
  nlohmann::json recomputed = nlohmann::json::array();
  for (const BatchRecomputed& item : summary.recomputed)
    recomputed.push_back({{"item", item.item}, {"reason", item.reason}});
  return {{"varen_version", version()},
          {"command_line", options.command_line},
          {"dataset", layout.root},
          {"out", out_dir},
          {"started", started},
          {"finished", utc_now()},
          {"shard", {{"index", options.shard.index}, {"count", options.shard.count}}},
          {"resume", options.resume},
          {"units", model::units_name(options.units)},
          {"threads", threads},
          {"jobs", options.jobs},
          {"threads_per_job", threads_per_job},
          {"model", {{"path", options.model_path}, {"crc32", fingerprint.model_crc32}}},
          {"configs",
           {{"run", {{"path", config.source}, {"crc32", config.hash}}},
            {"prototype_schedule", {{"path", config.prototype_source}, {"crc32", config.prototype_hash}}},
            {"tracking_schedule", {{"path", config.tracking_source}, {"crc32", config.tracking_hash}}},
            {"postclean_config", {{"path", config.postclean_source}, {"crc32", config.postclean_hash}}},
            {"refine_config", {{"path", config.refine_source}, {"crc32", config.refine_hash}}},
            {"quality_config", {{"path", config.quality_source}, {"crc32", config.quality_hash}}},
            {"personal_shape_config",
             {{"path", config.personal_shape_source}, {"crc32", config.personal_shape_hash}}}}},
          {"counts",
           {{"horses", summary.horses},
            {"sequences", summary.sequences},
            {"frames", summary.frames},
            {"frames_ok", summary.frames_ok},
            {"frames_failed", summary.frames_failed},
            {"frames_resumed", summary.frames_resumed},
            {"frames_exported", summary.frames_exported},
            {"frames_withheld", summary.frames_withheld},
            {"withheld_by_flag", summary.withheld_by_flag},
            {"prototypes_ok", summary.prototypes_ok},
            {"prototypes_failed", summary.prototypes_failed}}},
          {"prototypes", summary.prototypes},
          {"export",
           {{"far_point_mm", 1e3 * config.screening.far_point_distance},
            {"max_far_fraction", config.screening.max_far_fraction},
            {"withheld_flags", config.screening.withheld_flags},
            {"export_flagged", config.screening.export_flagged}}},
          {"failures", failures},
          {"recomputed", recomputed},
          {"notes", summary.notes},
          {"timings",
           {{"total_seconds", summary.seconds},
            {"peak_memory_mb", peak_memory_mb()},
            {"prototypes_seconds", prototype_seconds},
            {"sequences_seconds", sequence_seconds},
            {"frames_per_minute",
             sequence_seconds > 0.0 ? 60.0 * (summary.frames - summary.frames_resumed) / sequence_seconds : 0.0},
            {"prototype_phases", prototype_phases.to_json()},
            {"frame_phases", frame_phases.to_json()}}}};
}

}  // namespace

int BatchPlan::work_items() const {
  int count = static_cast<int>(horses.size());
  for (const DatasetSequence* sequence : sequences) count += static_cast<int>(sequence->frames.size());
  return count;
}

BatchPlan plan_batch(const DatasetLayout& layout, const Shard& shard) {
  BatchPlan plan;
  plan.sequences = shard_sequences(layout, shard);
  std::set<std::string> needed;
  for (const DatasetSequence* sequence : plan.sequences) needed.insert(sequence->horse);
  // A horse without sequences goes to one shard by its position, so the shards together fit
  // every prototype a whole-dataset run fits.
  int alone = 0;
  for (const DatasetHorse& horse : layout.horses) {
    const bool own = horse.sequences.empty() && alone++ % shard.count == shard.index;
    if (shard.count <= 1 || needed.count(horse.name) || own) plan.horses.push_back(&horse);
  }
  return plan;
}

std::string summary_file_name(const Shard& shard) {
  if (shard.count <= 1) return "summary.json";
  return "summary-shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".json";
}

BatchSummary register_dataset(const model::BodyModel& model, const DatasetLayout& layout, const std::string& out_dir,
                              const RegisterConfig& config, const BatchOptions& options, ProgressReporter& progress) {
  if (options.model_path.empty())
    throw Error("register_dataset: BatchOptions::model_path is empty (the model file fingerprints the outputs)");
  const model::Stopwatch started;
  const std::string started_utc = utc_now();
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error) throw file_error(out_dir, "cannot create the output folder: " + error.message());
  const std::string purpose =
      options.shard.count <= 1 ? std::string("varen register")
                               : "varen register, shard " + std::to_string(options.shard.index) + " of " +
                                     std::to_string(options.shard.count);
  const std::unique_ptr<OutputLock> run_lock =
      lock_output_folder(out_dir, options.shard, purpose, [&](const std::string& note) { progress.note(note); });

  const int threads = model::resolve_threads(options.threads);
  const int jobs = std::max(1, options.jobs);
  const int threads_per_job = std::max(1, threads / jobs);
  const std::string model_crc32 = options.model_preparation.empty()
                                      ? path_crc32_hex(options.model_path)
                                      : crc32_hex(path_crc32_hex(options.model_path) + options.model_preparation);
  const RunFingerprint fingerprint{model_crc32, config.hash, threads_per_job};
  const BatchContext context{
      model, config, options, out_dir, layout.root, fingerprint, step_options(config, threads_per_job), progress};

  const BatchPlan plan = plan_batch(layout, options.shard);
  const std::vector<const DatasetHorse*>& horses = plan.horses;
  const std::vector<const DatasetSequence*>& sequences = plan.sequences;

  BatchSummary summary;
  summary.notes = layout.notes;
  for (const std::string& note : layout.notes) progress.note(note);
  summary.horses = static_cast<int>(horses.size());
  summary.sequences = static_cast<int>(sequences.size());
  for (const DatasetSequence* sequence : sequences) summary.frames += static_cast<int>(sequence->frames.size());

  std::vector<PrototypeOutcome> prototypes(horses.size());
  model::parallel_for_each_index(static_cast<int>(horses.size()), jobs, [&](int h) {
    prototypes[static_cast<size_t>(h)] = run_prototype(context, *horses[static_cast<size_t>(h)], PrototypeTurn::IfFree);
  });
  // Those another shard was fitting: by now most are done.
  std::vector<int> busy;
  for (size_t h = 0; h < horses.size(); ++h)
    if (prototypes[h].busy) busy.push_back(static_cast<int>(h));
  model::parallel_for_each_index(static_cast<int>(busy.size()), jobs, [&](int b) {
    const size_t h = static_cast<size_t>(busy[static_cast<size_t>(b)]);
    prototypes[h] = run_prototype(context, *horses[h], PrototypeTurn::AfterOthers);
  });
  const double prototype_seconds = started.seconds();
  std::map<std::string, const PrototypeOutcome*> prototype_of;
  PhaseTimes prototype_phases, frame_phases;
  for (size_t h = 0; h < horses.size(); ++h) {
    prototype_of[horses[h]->name] = &prototypes[h];
    prototype_phases.add(prototypes[h].times);
    if (!prototypes[h].recomputed.empty())
      summary.recomputed.push_back({horses[h]->name + "/prototype", prototypes[h].recomputed});
    summary.prototypes[horses[h]->name] =
        !prototypes[h].ok ? "failed" : (prototypes[h].resumed ? "reused" : "fitted");
    if (prototypes[h].ok) {
      ++summary.prototypes_ok;
    } else {
      ++summary.prototypes_failed;
      summary.failures.push_back({horses[h]->name + "/prototype", prototypes[h].reason});
    }
  }

  const model::Stopwatch sequences_started;
  std::vector<SequenceOutcome> outcomes(sequences.size());
  model::parallel_for_each_index(static_cast<int>(sequences.size()), jobs, [&](int s) {
    const DatasetSequence& sequence = *sequences[static_cast<size_t>(s)];
    outcomes[static_cast<size_t>(s)] = run_sequence(context, sequence, *prototype_of.at(sequence.horse));
  });
  const double sequence_seconds = sequences_started.seconds();
  for (const SequenceOutcome& outcome : outcomes) {
    summary.frames_ok += outcome.frames_ok;
    summary.frames_failed += outcome.frames_failed;
    summary.frames_resumed += outcome.frames_resumed;
    summary.frames_exported += outcome.frames_exported;
    summary.frames_withheld += outcome.frames_withheld;
    for (const auto& [flag, count] : outcome.withheld_by_flag) summary.withheld_by_flag[flag] += count;
    frame_phases.add(outcome.times);
    summary.failures.insert(summary.failures.end(), outcome.failures.begin(), outcome.failures.end());
    summary.recomputed.insert(summary.recomputed.end(), outcome.recomputed.begin(), outcome.recomputed.end());
  }
  summary.seconds = started.seconds();
  summary.summary_path = (fs::path(out_dir) / summary_file_name(options.shard)).string();
  const nlohmann::json document =
      summary_json(summary, options, config, fingerprint, layout, out_dir, threads, threads_per_job, started_utc,
                   prototype_seconds, sequence_seconds, prototype_phases, frame_phases);
  write_file_atomically(summary.summary_path, document.dump(2) + "\n");
  return summary;
}

}  // namespace varen::tools

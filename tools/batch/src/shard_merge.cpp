#include "varen/tools/batch/shard_merge.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "register_items.h"
#include "varen/model/error.h"
#include "varen/model/io/json_config.h"
#include "varen/tools/batch/dataset_shard.h"
#include "varen/tools/batch/register_dataset.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

// What every shard of one run has in common with shard 0.
const char* const kSameRunKeys[] = {"varen_version", "dataset", "units", "threads_per_job", "model", "configs",
                                    "export"};

const char* const kSummedCounts[] = {"sequences",       "frames",          "frames_ok",      "frames_failed",
                                     "frames_resumed",  "frames_exported", "frames_withheld"};

// The model path may differ between hosts; the bytes (CRC-32) may not.
nlohmann::json comparable(const char* key, const nlohmann::json& value) {
  if (std::string(key) == "model") return value.at("crc32");
  if (std::string(key) == "configs") {
    nlohmann::json hashes = nlohmann::json::object();
    for (const auto& [name, config] : value.items()) hashes[name] = config.at("crc32");
    return hashes;
  }
  return value;
}

int prototype_rank(const std::string& status) {
  if (status == "fitted") return 2;
  if (status == "reused") return 1;
  return 0;
}

// Appends the {item, reason} entries of `from` that `into` lacks.
void add_items_once(nlohmann::json& into, const nlohmann::json& from, std::set<std::string>& seen) {
  for (const nlohmann::json& entry : from) {
    const std::string key = entry.at("item").get<std::string>() + "\n" + entry.at("reason").get<std::string>();
    if (seen.insert(key).second) into.push_back(entry);
  }
}

}  // namespace

nlohmann::json merge_shard_summaries(const std::string& out_dir, int count,
                                     const std::vector<std::string>& command_line) {
  if (count < 2) throw Error("merge_shard_summaries: a sharded run has at least 2 shards, got " + std::to_string(count));
  std::vector<nlohmann::json> shards;
  std::vector<std::string> names, missing;
  for (int index = 0; index < count; ++index) {
    const std::string name = summary_file_name(Shard{index, count});
    const fs::path path = fs::path(out_dir) / name;
    if (!fs::exists(path)) {
      missing.push_back(std::to_string(index));
      continue;
    }
    shards.push_back(model::read_json_file(path.string()));
    names.push_back(name);
  }
  if (!missing.empty()) {
    std::string list;
    for (const std::string& index : missing) list += (list.empty() ? "" : ", ") + index;
    throw file_error(out_dir, std::to_string(missing.size()) + " of " + std::to_string(count) +
                                  " shards have no summary (shard " + list +
                                  "): run them (varen register ... --shard i/" + std::to_string(count) +
                                  " --resume) and merge again");
  }

  const nlohmann::json& first = shards.front();
  nlohmann::json merged = first;
  nlohmann::json shard_entries = nlohmann::json::array();
  nlohmann::json failures = nlohmann::json::array(), recomputed = nlohmann::json::array();
  std::set<std::string> seen_failures, seen_recomputed;
  std::map<std::string, std::string> prototypes;
  std::map<std::string, int> summed, withheld_by_flag;
  std::map<std::string, double> timings;
  PhaseTimes prototype_phases, frame_phases;
  double peak_memory_mb = 0.0;
  bool resume = false;
  std::string started = first.at("started"), finished = first.at("finished");
  try {
    for (size_t s = 0; s < shards.size(); ++s) {
      const nlohmann::json& shard = shards[s];
      const std::string source = (fs::path(out_dir) / names[s]).string();
      for (const char* key : kSameRunKeys)
        if (comparable(key, shard.at(key)) != comparable(key, first.at(key)))
          throw key_error(source, key,
                           "differs from " + names.front() + " (a summary of another run; re-run that shard)");
      if (shard.at("shard").at("count") != count || shard.at("shard").at("index") != static_cast<int>(s))
        throw key_error(source, "shard", "does not name this file's shard");
      const nlohmann::json& counts = shard.at("counts");
      for (const char* key : kSummedCounts) summed[key] += counts.at(key).get<int>();
      for (const auto& [flag, frames] : counts.at("withheld_by_flag").items()) withheld_by_flag[flag] += frames.get<int>();
      for (const auto& [horse, status] : shard.at("prototypes").items()) {
        std::string& best = prototypes[horse];
        if (best.empty() || prototype_rank(status) > prototype_rank(best)) best = status.get<std::string>();
      }
      add_items_once(failures, shard.at("failures"), seen_failures);
      add_items_once(recomputed, shard.at("recomputed"), seen_recomputed);
      const nlohmann::json& shard_timings = shard.at("timings");
      for (const char* key : {"total_seconds", "prototypes_seconds", "sequences_seconds"})
        timings[key] += shard_timings.at(key).get<double>();
      peak_memory_mb = std::max(peak_memory_mb, shard_timings.value("peak_memory_mb", 0.0));
      prototype_phases.add(PhaseTimes::from_json(shard_timings.at("prototype_phases")));
      frame_phases.add(PhaseTimes::from_json(shard_timings.at("frame_phases")));
      resume = resume || shard.at("resume").get<bool>();
      started = std::min(started, shard.at("started").get<std::string>());
      finished = std::max(finished, shard.at("finished").get<std::string>());
      shard_entries.push_back({{"index", s},
                               {"summary", names[s]},
                               {"command_line", shard.at("command_line")},
                               {"started", shard.at("started")},
                               {"finished", shard.at("finished")},
                               {"resume", shard.at("resume")},
                               {"total_seconds", shard_timings.at("total_seconds")},
                               {"counts", counts}});
    }
  } catch (const nlohmann::json::exception& error) {
    throw file_error(out_dir, std::string("a shard summary lacks a key of its format: ") + error.what());
  }

  nlohmann::json& counts = merged["counts"];
  for (const auto& [key, value] : summed) counts[key] = value;
  counts["withheld_by_flag"] = withheld_by_flag;
  counts["horses"] = prototypes.size();
  counts["prototypes_ok"] = std::count_if(prototypes.begin(), prototypes.end(),
                                          [](const auto& entry) { return entry.second != "failed"; });
  counts["prototypes_failed"] = std::count_if(prototypes.begin(), prototypes.end(),
                                              [](const auto& entry) { return entry.second == "failed"; });
  merged["prototypes"] = prototypes;
  merged["failures"] = failures;
  merged["recomputed"] = recomputed;
  merged["command_line"] = command_line;
  merged["shard"] = {{"index", 0}, {"count", 1}};
  merged["resume"] = resume;
  merged["started"] = started;
  merged["finished"] = finished;
  nlohmann::json& merged_timings = merged["timings"];
  for (const auto& [key, value] : timings) merged_timings[key] = value;
  const int computed_frames = summed["frames"] - summed["frames_resumed"];
  merged_timings["frames_per_minute"] =
      timings["sequences_seconds"] > 0.0 ? 60.0 * computed_frames / timings["sequences_seconds"] : 0.0;
  merged_timings["peak_memory_mb"] = peak_memory_mb;
  merged_timings["prototype_phases"] = prototype_phases.to_json();
  merged_timings["frame_phases"] = frame_phases.to_json();
  merged["merged_shards"] = shard_entries;
  return merged;
}

}  // namespace varen::tools

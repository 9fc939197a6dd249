#include "varen/tools/annotate/flagged_frames.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>

#include "varen/model/error.h"
#include "varen/model/io/json_config.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A word the shell passes through as it is, or the word in single quotes.
std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string("-_./=:,+@%").find(c) != std::string::npos;
  });
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The run's command line with --resume, from summary.json (or a shard's summary when the run was
// sharded); without one, the plain command over the dataset and out folders.
std::string resume_command(const fs::path& out_root, const fs::path& dataset_root) {
  fs::path summary = out_root / "summary.json";
  if (!fs::is_regular_file(summary)) {
    for (const auto& entry : fs::directory_iterator(out_root)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("summary-shard-", 0) == 0 && entry.path().extension() == ".json") summary = entry.path();
    }
  }
  std::vector<std::string> words;
  if (fs::is_regular_file(summary)) {
    const json document = model::read_json_file(summary.string());
    if (document.is_object() && document.contains("command_line") && document["command_line"].is_array()) {
      for (const json& word : document["command_line"])
        words.push_back(word.is_string() ? word.get<std::string>() : word.dump());
    }
  }
  if (words.empty()) words = {"varen", "register", dataset_root.string(), "--out", out_root.string()};
  if (std::find(words.begin(), words.end(), "--resume") == words.end()) words.push_back("--resume");
  std::string command;
  for (const std::string& word : words) command += (command.empty() ? "" : " ") + shell_word(word);
  return command;
}

// Why a frame needs landmarks, one entry per reason; empty when it does not.
std::vector<std::string> flag_reasons(const model::JsonField& metrics, double slip_median_mm) {
  std::vector<std::string> reasons;
  const json& m = metrics.value();
  if (m.value("status", "") != "ok") reasons.push_back("failed: " + m.value("reason", std::string("no reason given")));
  if (m.contains("flags") && m["flags"].is_array()) {
    for (const json& flag : m["flags"]) {
      if (flag.is_string()) reasons.push_back(flag.get<std::string>());
      if (flag.is_object())
        reasons.push_back(flag.value("name", std::string("flag")) + ": " + flag.value("reason", ""));
    }
  }
  const json* median = nullptr;
  if (m.contains("fit") && m["fit"].contains("scan_to_mesh_mm") && m["fit"]["scan_to_mesh_mm"].contains("median"))
    median = &m["fit"]["scan_to_mesh_mm"]["median"];
  if (median && median->is_number() && median->get<double>() > slip_median_mm) {
    std::ostringstream text;
    text << "slipped: scan-to-mesh median " << median->get<double>() << " mm (over " << slip_median_mm << " mm)";
    reasons.push_back(text.str());
  }
  return reasons;
}

// The raw scan of a frame: metrics.json's inputs.dataset_path (the dataset root relative to the out
// folder and the scan relative to the root), else its "scan" as recorded.
fs::path raw_scan(const model::JsonField& metrics, const fs::path& out_root, fs::path* dataset_root) {
  const json& m = metrics.value();
  if (m.contains("inputs") && m["inputs"].is_object() && m["inputs"].contains("dataset_path")) {
    const model::JsonField place = metrics["inputs"]["dataset_path"];
    *dataset_root = out_root / place["root"].text();
    const fs::path scan = *dataset_root / place["scan"].text();
    if (fs::is_regular_file(scan)) return scan.lexically_normal();
    throw place["scan"].error("the frame's raw scan " + scan.string() + " does not exist");
  }
  const fs::path scan = metrics["scan"].text();
  if (!fs::is_regular_file(scan))
    throw metrics["scan"].error("the frame's raw scan " + scan.string() + " does not exist");
  return scan;
}

}  // namespace

FlaggedFrames read_flagged_frames(const std::string& run_sequence_dir, double slip_median_mm) {
  const fs::path sequence = fs::absolute(run_sequence_dir).lexically_normal();
  const fs::path sequence_dir = sequence.filename().empty() ? sequence.parent_path() : sequence;
  if (!fs::is_directory(sequence_dir) || sequence_dir.parent_path().filename() != "sequences") {
    throw file_error(run_sequence_dir,
                     "not a sequence folder of a `varen register` output (OUT/<horse>/sequences/<seq>)");
  }
  // Relative to the working folder, as the user named it, for the paths the page and prints show.
  const fs::path given = fs::path(run_sequence_dir).lexically_normal();
  const fs::path out_root = (given.filename().empty() ? given.parent_path() : given) / ".." / ".." / "..";
  std::vector<fs::path> frame_dirs;
  for (const auto& entry : fs::directory_iterator(sequence_dir)) {
    if (entry.is_directory()) frame_dirs.push_back(entry.path().filename());
  }
  std::sort(frame_dirs.begin(), frame_dirs.end());
  FlaggedFrames result;
  fs::path dataset_root;
  for (const fs::path& name : frame_dirs) {
    const fs::path frame_dir = (given.filename().empty() ? given.parent_path() : given) / name;
    const fs::path metrics_path = frame_dir / "metrics.json";
    if (!fs::is_regular_file(metrics_path)) continue;
    ++result.frames;
    const json document = model::read_json_file(metrics_path.string());
    const model::JsonField metrics(document, metrics_path.string());
    const std::vector<std::string> reasons = flag_reasons(metrics, slip_median_mm);
    if (reasons.empty()) continue;
    const fs::path scan = raw_scan(metrics, out_root.lexically_normal(), &dataset_root);
    AnnotationItem item;
    item.scan_path = scan.string();
    item.frame_stem = scan.stem().string();
    item.landmarks_path = (scan.parent_path() / "landmarks.json").string();
    if (fs::is_regular_file(frame_dir / "model.ply")) item.mesh_path = (frame_dir / "model.ply").string();
    for (const std::string& reason : reasons) item.note += (item.note.empty() ? "" : "; ") + reason;
    result.items.push_back(item);
  }
  if (result.frames == 0) throw file_error(run_sequence_dir, "no frame folder with metrics.json");
  result.resume_command = resume_command(out_root.lexically_normal(), dataset_root);
  return result;
}

}  // namespace varen::tools

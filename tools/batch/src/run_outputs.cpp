#include "varen/tools/batch/run_outputs.h"

#include <algorithm>
#include <filesystem>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/registration/frame_quality.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> sorted_subfolders(const fs::path& dir) {
  std::vector<fs::path> folders;
  std::error_code error;
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
    if (it->is_directory(error)) folders.push_back(it->path());
  }
  std::sort(folders.begin(), folders.end());
  return folders;
}

bool is_file(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

std::vector<std::string> flag_names(const nlohmann::json& flags) {
  std::vector<std::string> names;
  if (flags.is_array()) {
    // Names, or objects {"name", "reason"} as `varen register` writes them.
    for (const auto& flag : flags) {
      if (flag.is_string()) names.push_back(flag.get<std::string>());
      if (flag.is_object() && flag.contains("name") && flag["name"].is_string())
        names.push_back(flag["name"].get<std::string>());
    }
  } else if (flags.is_object()) {
    // {"name": true, ...}: a flag is raised when its value is true (or any non-false, non-null value).
    for (const auto& [name, value] : flags.items()) {
      if (!value.is_null() && !(value.is_boolean() && !value.get<bool>())) names.push_back(name);
    }
  }
  return names;
}

// The frame's status from metrics.json; missing meshes make it failed whatever the file says.
FrameOutputs read_frame(const fs::path& dir, const std::string& horse, const std::string& sequence,
                        const std::string& frame) {
  FrameOutputs out;
  out.horse = horse;
  out.sequence = sequence;
  out.frame = frame;
  out.dir = dir.string();
  if (is_file(dir / "refined.ply")) {
    out.mesh_path = (dir / "refined.ply").string();
    out.mesh_source = "refined";
  } else if (is_file(dir / "model.ply")) {
    out.mesh_path = (dir / "model.ply").string();
    out.mesh_source = "model";
  }
  if (is_file(dir / "model.ply")) out.model_mesh_path = (dir / "model.ply").string();
  if (is_file(dir / "scan.ply")) out.scan_path = (dir / "scan.ply").string();
  if (is_file(dir / "cleaned.ply")) out.cleaned_path = (dir / "cleaned.ply").string();

  const fs::path metrics_path = dir / "metrics.json";
  std::string failure;
  if (!is_file(metrics_path)) {
    failure = "metrics.json missing";
  } else {
    nlohmann::json metrics;
    try {
      metrics = nlohmann::json::parse(read_file(metrics_path.string()));
    } catch (const std::exception&) {
      metrics = nlohmann::json();
    }
    if (!metrics.is_object()) {
      failure = "metrics.json is not a JSON object";
    } else {
      if (metrics.contains("flags")) out.flags = flag_names(metrics["flags"]);
      const auto status = metrics.find("status");
      const auto reason = metrics.find("reason");
      const std::string reason_text = reason != metrics.end() && reason->is_string() ? reason->get<std::string>() : "";
      if (status != metrics.end() && !(status->is_string() && status->get<std::string>() == "ok")) {
        const std::string status_text = status->is_string() ? status->get<std::string>() : status->dump();
        failure = reason_text.empty() ? "status '" + status_text + "'" : reason_text;
      }
    }
  }
  if (failure.empty() && out.mesh_path.empty()) failure = "model.ply missing";
  if (failure.empty() && out.scan_path.empty()) failure = "scan.ply missing";
  out.ok = failure.empty();
  out.reason = failure;
  return out;
}

}  // namespace

BatchOutputs read_batch_outputs(const std::string& out_dir) {
  std::error_code error;
  if (!fs::exists(out_dir, error)) throw file_error(out_dir, "no such folder (expected the output of varen register)");
  if (!fs::is_directory(out_dir, error))
    throw file_error(out_dir, "not a folder (expected the output of varen register)");
  BatchOutputs outputs;
  outputs.root = out_dir;
  const fs::path root(out_dir);
  if (is_file(root / "summary.json")) {
    try {
      outputs.summary = nlohmann::json::parse(read_file((root / "summary.json").string()));
    } catch (const std::exception&) {
      outputs.notes.push_back("summary.json is not valid JSON; ignored");
    }
  }
  for (const fs::path& horse_dir : sorted_subfolders(root)) {
    const std::string horse = horse_dir.filename().string();
    HorseOutputs horse_out;
    horse_out.name = horse;
    const bool has_sequences = fs::is_directory(horse_dir / "sequences", error);
    horse_out.has_prototype = fs::is_directory(horse_dir / "prototype", error);
    if (!has_sequences && !horse_out.has_prototype) {
      outputs.notes.push_back(horse + "/: no prototype/ or sequences/ folder; ignored");
      continue;
    }
    if (horse_out.has_prototype) horse_out.prototype = read_frame(horse_dir / "prototype", horse, "", "prototype");
    if (has_sequences) {
      for (const fs::path& sequence_dir : sorted_subfolders(horse_dir / "sequences")) {
        SequenceOutputs sequence;
        sequence.horse = horse;
        sequence.name = sequence_dir.filename().string();
        sequence.dir = sequence_dir.string();
        for (const fs::path& frame_dir : sorted_subfolders(sequence_dir)) {
          sequence.frames.push_back(read_frame(frame_dir, horse, sequence.name, frame_dir.filename().string()));
        }
        if (sequence.frames.empty()) {
          outputs.notes.push_back(horse + "/sequences/" + sequence.name + "/: no frame folders; ignored");
          continue;
        }
        horse_out.sequences.push_back(std::move(sequence));
      }
    }
    outputs.horses.push_back(std::move(horse_out));
  }
  if (outputs.horses.empty()) {
    throw file_error(out_dir, "no registration outputs (expected <horse>/prototype/ or <horse>/sequences/ folders)");
  }
  return outputs;
}

std::string run_quality_config_path(const BatchOutputs& outputs) {
  const nlohmann::json::json_pointer recorded("/configs/quality_config/path");
  if (outputs.summary.is_object() && outputs.summary.contains(recorded)) {
    const nlohmann::json& path = outputs.summary.at(recorded);
    if (path.is_string() && is_file(path.get<std::string>())) return path.get<std::string>();
  }
  return registration::shipped_quality_config_path();
}

}  // namespace varen::tools

#pragma once
// Reading the output tree of `varen register`:
//   OUT/summary.json
//   OUT/<horse>/prototype/{params.json, model.ply, scan.ply, cleaned.ply, metrics.json}
//   OUT/<horse>/sequences/<seq>/<frame>/{params.json, model.ply, refined.ply (optional), scan.ply, cleaned.ply,
//                                       metrics.json}
// Only the layout is relied on. Reading is tolerant: a frame folder whose metrics.json is
// missing, unreadable or says "failed", or whose meshes are missing, is listed as failed with
// the reason; it never stops the reading of the rest.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace varen::tools {

// One registered scan: a sequence frame, or a horse's prototype.
struct FrameOutputs {
  std::string horse;
  std::string sequence;  // Empty for a prototype.
  std::string frame;     // The frame folder's name; "prototype" for a prototype.
  std::string dir;       // The folder holding the frame's files.
  bool ok = false;       // metrics.json says "ok" and the registration mesh and the scan exist.
  std::string reason;    // Why the frame failed (metrics.json's "reason", or the missing file); empty when ok.
  // The names of metrics.json's quality flags (strings or {"name", "reason"} objects), in order.
  std::vector<std::string> flags;
  // The registration the evaluation measures: refined.ply when present, else model.ply; empty
  // when neither exists.
  std::string mesh_path;
  std::string mesh_source;      // "refined", "model" or "" (none).
  std::string model_mesh_path;  // model.ply (the model fit), or empty when missing.
  std::string scan_path;        // scan.ply (post-cleaned), or empty when missing.
  std::string cleaned_path;     // cleaned.ply (the cleaned scan the fit used), or empty when missing.
  // The scan a frame is measured against: cleaned.ply, which still holds what the registration
  // missed, else scan.ply (a tree without cleaned.ply), which the post-cleaning cut around the
  // registration and so cannot show most of what it missed.
  const std::string& measured_scan_path() const { return cleaned_path.empty() ? scan_path : cleaned_path; }
};

struct SequenceOutputs {
  std::string horse;
  std::string name;
  std::string dir;
  std::vector<FrameOutputs> frames;  // Sorted by frame folder name.
};

struct HorseOutputs {
  std::string name;
  bool has_prototype = false;
  FrameOutputs prototype;                  // Valid when has_prototype.
  std::vector<SequenceOutputs> sequences;  // Sorted by name.
};

struct BatchOutputs {
  std::string root;
  std::vector<HorseOutputs> horses;  // Sorted by name.
  nlohmann::json summary;            // OUT/summary.json as read; null when absent or invalid.
  std::vector<std::string> notes;    // What was skipped and why (unknown entries, invalid summary.json).
};

// Reads the tree at `out_dir`. Throws varen::Error naming the folder when it does not exist, is
// not a folder, or holds no horse folder (a folder with prototype/ or sequences/).
BatchOutputs read_batch_outputs(const std::string& out_dir);

// The frame quality config the run used (summary.json's configs.quality_config.path) when that is
// a readable file, else the shipped share/configs/quality.json: its coverage radius says where a
// scan has data when the run is evaluated.
std::string run_quality_config_path(const BatchOutputs& outputs);

}  // namespace varen::tools

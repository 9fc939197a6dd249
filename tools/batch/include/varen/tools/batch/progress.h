#pragma once
// What a long batch run tells its user while it works. Four styles:
//   Live   one line rewritten in place (a terminal): done/total, rate, ETA, the last frame's error
//   Plain  one log line per finished item (files, pipes, cluster logs)
//   Json   one JSON object per line: {"event": "frame"|"note"|"done", ...} for machines
//   Quiet  nothing but the final line of finish()
// Safe to call from several threads at once.

#include <iosfwd>
#include <mutex>
#include <string>

#include "varen/model/stopwatch.h"

namespace varen::tools {

enum class ProgressStyle { Live, Plain, Json, Quiet };

// Live when `stream_is_terminal`, else Plain; `quiet` and `json` (the CLI's --quiet, --log-json) win.
ProgressStyle choose_progress_style(bool stream_is_terminal, bool quiet, bool json);

// One finished unit of work: a prototype fit or a tracked frame.
struct ProgressEvent {
  std::string item;               // e.g. "horse_000/walk/frame_000012" or "horse_000/prototype".
  std::string status;             // "ok", "failed" or "skipped" (valid outputs of an earlier run).
  std::string reason;             // Why it failed; empty otherwise.
  double scan_to_mesh_mm = -1.0;  // Mean scan-to-mesh distance; < 0 when there is none.
  double seconds = 0.0;           // Wall time of the item.
};

class ProgressReporter {
 public:
  // `total`: the units of work the run will report (skipped ones included).
  ProgressReporter(std::ostream& out, ProgressStyle style, int total);
  // A message that is not a unit of work (a note on the dataset, a warning).
  void note(const std::string& message);
  void report(const ProgressEvent& event);
  // Ends the live line and prints `summary` (in every style; as {"event": "done"} for Json).
  void finish(const std::string& summary);

 private:
  void draw_live_line(const ProgressEvent& last);

  std::ostream& out_;
  ProgressStyle style_;
  int total_;
  int done_ = 0;
  int computed_ = 0;  // Done in this run (not skipped): the rate's numerator.
  int failed_ = 0;
  model::Stopwatch started_;
  std::mutex mutex_;
};

// "1h02m", "3m07s", "12s".
std::string format_duration(double seconds);

}  // namespace varen::tools

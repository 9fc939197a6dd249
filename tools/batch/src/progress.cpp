#include "varen/tools/batch/progress.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>

namespace varen::tools {
namespace {

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

}  // namespace

ProgressStyle choose_progress_style(bool stream_is_terminal, bool quiet, bool json) {
  if (quiet) return ProgressStyle::Quiet;
  if (json) return ProgressStyle::Json;
  return stream_is_terminal ? ProgressStyle::Live : ProgressStyle::Plain;
}

std::string format_duration(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  const long hours = total / 3600, minutes = (total % 3600) / 60, rest = total % 60;
  char text[64];
  if (hours > 0)
    std::snprintf(text, sizeof text, "%ldh%02ldm", hours, minutes);
  else if (minutes > 0)
    std::snprintf(text, sizeof text, "%ldm%02lds", minutes, rest);
  else
    std::snprintf(text, sizeof text, "%lds", rest);
  return text;
}

ProgressReporter::ProgressReporter(std::ostream& out, ProgressStyle style, int total)
    : out_(out), style_(style), total_(total) {}

void ProgressReporter::note(const std::string& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  switch (style_) {
    case ProgressStyle::Quiet:
      return;
    case ProgressStyle::Json:
      out_ << nlohmann::json{{"event", "note"}, {"message", message}}.dump() << "\n";
      break;
    case ProgressStyle::Live:
      out_ << "\r\033[K"
           << "note: " << message << "\n";
      break;
    case ProgressStyle::Plain:
      out_ << "note: " << message << "\n";
      break;
  }
  out_.flush();
}

void ProgressReporter::report(const ProgressEvent& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++done_;
  if (event.status != "skipped") ++computed_;
  if (event.status == "failed") ++failed_;
  switch (style_) {
    case ProgressStyle::Quiet:
      return;
    case ProgressStyle::Json: {
      nlohmann::json line = {{"event", "frame"}, {"item", event.item}, {"status", event.status},
                             {"done", done_},    {"total", total_},    {"seconds", event.seconds}};
      if (!event.reason.empty()) line["reason"] = event.reason;
      if (event.scan_to_mesh_mm >= 0.0) line["scan_to_mesh_mm"] = event.scan_to_mesh_mm;
      out_ << line.dump() << "\n";
      break;
    }
    case ProgressStyle::Plain: {
      out_ << "[" << done_ << "/" << total_ << "] " << event.item << " " << event.status;
      if (event.scan_to_mesh_mm >= 0.0) out_ << " scan-to-mesh " << fixed(event.scan_to_mesh_mm, 2) << " mm";
      if (event.status != "skipped") out_ << " " << fixed(event.seconds, 1) << " s";
      if (!event.reason.empty()) out_ << ": " << event.reason;
      out_ << "\n";
      break;
    }
    case ProgressStyle::Live:
      if (event.status == "failed")
        out_ << "\r\033[K"
             << "failed: " << event.item << ": " << event.reason << "\n";
      draw_live_line(event);
      break;
  }
  out_.flush();
}

void ProgressReporter::draw_live_line(const ProgressEvent& last) {
  const double elapsed = started_.seconds();
  const double rate = elapsed > 0.0 ? computed_ / elapsed : 0.0;
  out_ << "\r\033[K" << done_ << "/" << total_ << " done";
  if (failed_ > 0) out_ << ", " << failed_ << " failed";
  if (rate > 0.0) {
    out_ << ", " << fixed(rate * 60.0, 1) << "/min, ETA " << format_duration((total_ - done_) / rate);
  }
  out_ << " | " << last.item;
  if (last.scan_to_mesh_mm >= 0.0) out_ << " " << fixed(last.scan_to_mesh_mm, 2) << " mm";
}

void ProgressReporter::finish(const std::string& summary) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (style_ == ProgressStyle::Json) {
    out_ << nlohmann::json{{"event", "done"}, {"message", summary}, {"seconds", started_.seconds()}}.dump() << "\n";
  } else {
    if (style_ == ProgressStyle::Live) out_ << "\r\033[K";
    out_ << summary << "\n";
  }
  out_.flush();
}

}  // namespace varen::tools

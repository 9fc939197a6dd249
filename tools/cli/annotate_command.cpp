// `varen annotate SCAN | --frames RUN_SEQ_DIR`: a local page to click landmarks on scans
// (tools/annotate/annotate_server.h), saving them where `varen fit` and `varen register` read them.

#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "varen/registration/model_fit.h"
#include "varen/tools/annotate/annotate_server.h"
#include "varen/tools/annotate/annotation_session.h"
#include "varen/tools/annotate/flagged_frames.h"

namespace varen::cli {
namespace {

struct AnnotateFlags {
  ModelFlags model;
  std::string scan, landmarks, frames;
  model::Units units = model::Units::Auto;
  int port = 0;
};

}  // namespace

void add_annotate_command(CLI::App& app) {
  auto flags = std::make_shared<AnnotateFlags>();
  CLI::App* annotate = app.add_subcommand(
      "annotate",
      "Serve a local page (127.0.0.1, a random token in the URL) to click landmarks on a scan, or on the "
      "flagged frames of a `varen register` sequence, and save them as landmark JSON");
  annotate->add_option("scan", flags->scan, "Scan (PLY, OBJ, OFF or PCD) to annotate");
  annotate->add_option("--landmarks", flags->landmarks,
                       "Landmark file to write (default: <scan stem>.landmarks.json beside the scan; for a frame "
                       "in a dataset's sequences/<seq>/ folder, that sequence's landmarks.json)");
  annotate->add_option("--frames", flags->frames,
                       "A sequence folder of a `varen register` output (OUT/<horse>/sequences/<seq>): annotate "
                       "its failed, flagged and slipped frames, in the dataset's sequence landmarks.json");
  annotate->add_option("--port", flags->port, "Port on 127.0.0.1 (0: a free one)")
      ->check(whole_number(0, 65535))
      ->capture_default_str();
  add_model_flag(*annotate, flags->model);
  add_units_flag(*annotate, flags->units);
  annotate->callback([flags] {
    if (flags->scan.empty() == flags->frames.empty()) throw UsageError("annotate: give either SCAN or --frames");
    if (!flags->frames.empty() && !flags->landmarks.empty())
      throw UsageError("annotate: --landmarks is for one SCAN; --frames writes each sequence's landmarks.json");
    std::vector<tools::AnnotationItem> items;
    std::string resume_command;
    if (flags->frames.empty()) {
      items.push_back(tools::scan_item(flags->scan, flags->landmarks));
    } else {
      tools::FlaggedFrames flagged =
          tools::read_flagged_frames(flags->frames, registration::FitOptions{}.slip_scan_to_mesh_mm);
      if (flagged.items.empty()) {
        std::cout << flags->frames << ": none of " << flagged.frames << " frames is failed, flagged or slipped\n";
        return;
      }
      std::cout << flags->frames << ": " << flagged.items.size() << " of " << flagged.frames << " frames to annotate\n";
      items = std::move(flagged.items);
      resume_command = flagged.resume_command;
    }
    const model::BodyModel body = load_model_flag(flags->model, true);
    tools::AnnotationSession session(body, items, flags->units);
    tools::AnnotateServerOptions options;
    options.port = flags->port;
    tools::AnnotateServer server(session, options);
    for (const tools::AnnotationItem& item : session.items())
      std::cout << item.scan_path << " -> " << item.landmarks_path << (item.note.empty() ? "" : " (" + item.note + ")")
                << "\n";
    if (!resume_command.empty()) std::cout << "after saving, re-run those frames with:\n  " << resume_command << "\n";
    std::cout << "open " << server.url() << "\n(Ctrl-C stops the server)" << std::endl;
    server.run();
  });
}

}  // namespace varen::cli

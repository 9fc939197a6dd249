#pragma once
// Each subcommand of the `varen` CLI lives in its own file and registers itself here.
// A command parses its flags into the library's option structs, calls the library, writes
// outputs; errors propagate as varen::Error and main() turns them into one line and exit 1.

#include <CLI/CLI.hpp>

namespace varen::cli {

// One add_<name>_command(CLI::App&) per subcommand file, called from main.cpp.

// `varen synth capture` and `varen synth dataset`: the capture simulator (synth_command.cpp).
void add_synth_command(CLI::App& app);
// `varen model info|eval|export` (model_command.cpp). Returns the `model` group so further
// model subcommands (in their own files) can register under it.
CLI::App& add_model_command(CLI::App& app);

// `varen model build` (model_build_command.cpp), registered under the `model` group.
void add_model_build_command(CLI::App& model_group);

// `varen render` (render_command.cpp).
void add_render_command(CLI::App& app);

// `varen fit` (fit_command.cpp): prototype fit of shape and pose to one scan.
void add_fit_command(CLI::App& app);

// `varen track` (track_command.cpp): track a sequence of scans with the shape fixed.
void add_track_command(CLI::App& app);
// `model convert PATH --out model.npz`, added to the `model` group (tools/cli/model_convert_command.cpp).
void add_model_convert_command(CLI::App& model_group);

// `varen clean`: floor, handler, rope and outlier removal, resampling (clean_command.cpp).
void add_clean_command(CLI::App& app);
// `varen postclean`: boxes around the registered parts, scan-to-mesh flag (postclean_command.cpp).
void add_postclean_command(CLI::App& app);

// `varen eval OUT`: accuracy of a `varen register` output tree, eval.json + eval.csv (eval_command.cpp).
// Named apart from model_command.cpp's own add_eval_command (`varen model eval`).
void add_batch_eval_command(CLI::App& app);

// `varen report OUT`: a self-contained report.html of a `varen register` output tree (report_command.cpp).
void add_report_command(CLI::App& app);

// `varen refine`: model-free refinement of a fit and the frame's quality flags (refine_command.cpp).
void add_refine_command(CLI::App& app);
// `varen register DATASET --out OUT`: batch registration of a dataset (register_command.cpp).
void add_register_command(CLI::App& app);
// `varen merge-shards OUT --shards N`: summary.json of a sharded run (merge_shards_command.cpp).
void add_merge_shards_command(CLI::App& app);
// `varen annotate SCAN`: the local landmark annotation page (annotate_command.cpp).
void add_annotate_command(CLI::App& app);
// `varen learn shape|deformations OUT`: a model learned from a run's registrations (learn_command.cpp).
void add_learn_command(CLI::App& app);

}  // namespace varen::cli

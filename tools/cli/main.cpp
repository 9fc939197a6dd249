#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "cli_common.h"
#include "command_lookup.h"
#include "commands.h"
#include "varen/model/version.h"

namespace {

// Exit codes of every command (README.md, "The commands").
constexpr int kExitError = 1;  // bad input, failed work
constexpr int kExitUsage = 2;  // the command line does not parse

// A command line CLI11 refused: `--help` and `--version` print and exit 0; anything else is one
// error line (or, for a missing command, the usage of the group) and the usage exit code.
int parse_failure(const CLI::App& app, const CLI::ParseError& error, int argc, const char* const* argv) {
  if (error.get_exit_code() == 0) return app.exit(error);
  const varen::cli::CommandLookup lookup = varen::cli::look_up_command(app, argc, argv);
  if (!lookup.unknown.empty()) {
    std::cerr << "error: " << varen::cli::unknown_command_message(lookup) << "\n";
  } else if (lookup.missing) {
    std::cerr << lookup.group->help() << "error: varen" << (lookup.path.empty() ? "" : " " + lookup.path)
              << " needs a command\n";
  } else {
    std::cerr << "error: " << error.what() << "\n";
  }
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"varen: registration of the VAREN articulated horse model to 3D scans"};
  app.set_version_flag("--version", std::string("varen ") + varen::version());
  app.require_subcommand(1);
  varen::cli::add_synth_command(app);
  CLI::App& model_group = varen::cli::add_model_command(app);
  varen::cli::add_model_convert_command(model_group);
  varen::cli::add_model_build_command(model_group);
  varen::cli::add_render_command(app);
  varen::cli::add_fit_command(app);
  varen::cli::add_track_command(app);
  varen::cli::add_clean_command(app);
  varen::cli::add_batch_eval_command(app);
  varen::cli::add_report_command(app);
  varen::cli::add_postclean_command(app);
  varen::cli::add_refine_command(app);
  varen::cli::add_register_command(app);
  varen::cli::add_merge_shards_command(app);
  varen::cli::add_annotate_command(app);
  varen::cli::add_learn_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return parse_failure(app, error, argc, argv);
  } catch (const varen::cli::UsageError& error) {
    std::cerr << "error: " << error.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& error) {
    // The command that ran: the deepest subcommand parsed.
    const CLI::App* command = &app;
    while (!command->get_subcommands().empty()) command = command->get_subcommands().front();
    std::cerr << varen::cli::error_line(*command, error) << "\n";
    return kExitError;
  }
  return 0;
}

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.h"
#include "varen/model/error.h"
#include "varen/model/option_error.h"
#include "varen/model/version.h"

namespace {

// " (try --units mm or auto)" when the command that ran has a flag for the option the error is
// about ("points" -> --points), else nothing: the library's message speaks only of the data.
std::string flag_hint(const CLI::App& app, const varen::OptionError& error) {
  const CLI::App* command = &app;
  while (!command->get_subcommands().empty()) command = command->get_subcommands().front();
  std::string flag = "--" + error.option();
  for (char& c : flag)
    if (c == '_') c = '-';
  if (command->get_option_no_throw(flag) == nullptr) return "";
  return error.suggestion().empty() ? " (" + flag + ")" : " (try " + flag + " " + error.suggestion() + ")";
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  } catch (const varen::OptionError& error) {
    std::cerr << "error: " << error.what() << flag_hint(app, error) << "\n";
    return 1;
  } catch (const varen::Error& error) {
    std::cerr << "error: " << error.what() << "\n";
    return 1;
  } catch (const std::exception& error) {
    std::cerr << "error: " << error.what() << "\n";
    return 1;
  }
  return 0;
}

#pragma once
// Naming the command a command line asks for: CLI11 reports an unknown word where a command
// should be as "A subcommand is required"; this says which word is unknown and which known
// command is closest to it.

#include <CLI/CLI.hpp>
#include <string>

namespace varen::cli {

// Where the words of a command line lead through the command groups of `app`.
struct CommandLookup {
  const CLI::App* group = nullptr;  // the deepest app named, e.g. `varen model` for "model evl"
  std::string path;                 // the words naming it, e.g. "model" ("" for `varen` itself)
  std::string unknown;              // the first word that is not one of group's commands, or ""
  bool missing = false;             // the words end where `group` needs a command
};

// Follows argv[1..] through the subcommands while the words are not options (no leading '-').
CommandLookup look_up_command(const CLI::App& app, int argc, const char* const* argv);

// "unknown command 'regster' (did you mean 'register'?)", or with the known commands listed when
// none is close ("unknown command 'model frob' (commands: info, eval, ...)").
std::string unknown_command_message(const CommandLookup& lookup);

// Levenshtein distance: insertions, deletions and substitutions of one character.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace varen::cli

#pragma once
// Running the `varen` CLI from a test: header-only because the CLI's path (VAREN_CLI) is defined
// for the module test binaries, not for the support library.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "varen/model/io/atomic_file.h"

namespace varen::testing {

// Runs `varen ARGS` with stdout and stderr in files under `dir`; returns the exit code and, when
// `error` is given, the stderr text.
inline int run_varen(const std::string& args, const std::filesystem::path& dir, std::string* error = nullptr) {
  const std::filesystem::path err = dir / "stderr.txt";
  const std::string command =
      std::string(VAREN_CLI) + " " + args + " > " + (dir / "stdout.txt").string() + " 2> " + err.string();
  const int status = std::system(command.c_str());
  if (error) *error = read_file(err.string());
  return WEXITSTATUS(status);
}

}  // namespace varen::testing

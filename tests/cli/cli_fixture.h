#pragma once
// A temporary folder per test and `varen ARGS` run in it, for the tests of the command line itself.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/cli_run.h"

namespace varen::testing {

struct CliTest : ::testing::Test {
  std::filesystem::path dir;
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() / ("varen_cli_" + std::to_string(::getpid()) + "_" +
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  // Writes `bytes` to `name` under the folder; returns its path.
  std::string file(const std::string& name, const std::string& bytes = "x") const {
    std::filesystem::create_directories((dir / name).parent_path());
    std::ofstream(path(name), std::ios::binary) << bytes;
    return path(name);
  }
  // Runs `varen ARGS`; returns the exit code, stderr in `error`.
  int run(const std::string& args, std::string* error) const { return run_varen(args, dir, error); }
};

}  // namespace varen::testing

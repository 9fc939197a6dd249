// The exit codes of the CLI (0 ok, 1 error, 2 usage) and the messages of command lines that do
// not parse: unknown commands, missing commands, numbers out of range.

#include <algorithm>

#include "cli_fixture.h"

namespace varen::testing {
namespace {

using UsageErrors = CliTest;

// Expects the usage exit code and exactly `message` as the last line of stderr.
void expect_usage_error(int code, const std::string& error, const std::string& message) {
  EXPECT_EQ(code, 2) << error;
  EXPECT_GE(error.size(), message.size() + 1) << error;
  EXPECT_EQ(error.substr(error.size() - std::min(error.size(), message.size() + 1)), message + "\n") << error;
}

TEST_F(UsageErrors, HelpAndVersionExitZero) {
  std::string error;
  EXPECT_EQ(run("--help", &error), 0) << error;
  EXPECT_EQ(run("--version", &error), 0) << error;
  EXPECT_EQ(run("model --help", &error), 0) << error;
  EXPECT_EQ(run("clean --help", &error), 0) << error;
}

TEST_F(UsageErrors, UnknownCommandNamesTheClosestKnownOne) {
  std::string error;
  expect_usage_error(run("regster x", &error), error, "error: unknown command 'regster' (did you mean 'register'?)");
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
  expect_usage_error(run("model evl --out x.ply", &error), error,
                     "error: unknown command 'model evl' (did you mean 'model eval'?)");
  expect_usage_error(run("synth datset", &error), error,
                     "error: unknown command 'synth datset' (did you mean 'synth dataset'?)");
}

TEST_F(UsageErrors, UnknownCommandFarFromEveryKnownOneListsThem) {
  std::string error;
  expect_usage_error(run("frobnicate", &error), error,
                     "error: unknown command 'frobnicate' (commands: synth, model, render, fit, track, clean, eval, "
                     "report, postclean, refine, register, merge-shards, annotate, learn)");
}

TEST_F(UsageErrors, MissingCommandPrintsTheUsage) {
  std::string error;
  expect_usage_error(run("", &error), error, "error: varen needs a command");
  EXPECT_NE(error.find("Subcommands:"), std::string::npos) << error;
  expect_usage_error(run("model", &error), error, "error: varen model needs a command");
  EXPECT_NE(error.find("convert"), std::string::npos) << error;
}

TEST_F(UsageErrors, ParseErrorsOfCLI11AreUsageErrors) {
  std::string error;
  expect_usage_error(run("clean scan.ply", &error), error, "error: --out is required");
  expect_usage_error(run("clean scan.ply --out o.ply --units km", &error), error,
                     "error: --units: expected m, mm or auto, got 'km'");
}

TEST_F(UsageErrors, NumbersOutOfRangeSayWhatWasExpected) {
  std::string error;
  expect_usage_error(run("clean scan.ply --out o.ply --threads -1", &error), error,
                     "error: --threads: expected a whole number >= 0, got -1");
  expect_usage_error(run("fit scan.ply --out o --threads abc", &error), error,
                     "error: --threads: expected a whole number >= 0, got abc");
  expect_usage_error(run("clean scan.ply --out o.ply --threads 1.5", &error), error,
                     "error: --threads: expected a whole number >= 0, got 1.5");
  expect_usage_error(run("postclean s.ply --registration r.ply --out o.ply --margin -0.1", &error), error,
                     "error: --margin: expected a number >= 0, got -0.1");
  expect_usage_error(run("synth dataset --out d --landmark-fraction 2", &error), error,
                     "error: --landmark-fraction: expected a number in [0, 1], got 2");
  expect_usage_error(run("synth dataset --out d --horses 0", &error), error,
                     "error: --horses: expected a whole number >= 1, got 0");
  expect_usage_error(run("report o --clip-mm 0", &error), error, "error: --clip-mm: expected a number > 0, got 0");
  expect_usage_error(run("synth dataset --out d --foreign --vertices 10", &error), error,
                     "error: --vertices: expected a whole number in [500, 100000], got 10");
}

// Values the parser takes but the command cannot use are usage errors too, refused before any
// file is read (none of these files exist).
TEST_F(UsageErrors, FlagValuesTheCommandCannotUseAreUsageErrors) {
  std::string error;
  expect_usage_error(run("register " + path("d") + " --out " + path("o") + " --jobs 0", &error), error,
                     "error: --jobs: expected a positive count, got 0");
  expect_usage_error(run("register " + path("d") + " --out " + path("o") + " --shard 3/2", &error), error,
                     "error: --shard: expected i/N with 0 <= i < N (e.g. 0/4), got '3/2'");
  expect_usage_error(run("clean scan.ply --out o.ply --points 0", &error), error,
                     "error: --points: expected a positive count, got 0");
  expect_usage_error(run("clean scan.ply --out o.ply --up 0,1", &error), error,
                     "error: --up: expected three numbers x,y,z, got '0,1'");
  expect_usage_error(run("render --out " + path("r.png") + " --colors rainbow", &error), error,
                     "error: --colors: expected parts, muscles or none, got 'rainbow'");
  run("render --out " + path("r.png") + " --view top-down", &error);
  EXPECT_NE(error.find("top-down"), std::string::npos) << error;
  EXPECT_EQ(run("render --out " + path("r.png") + " --view top-down", &error), 2) << error;
  expect_usage_error(run("synth dataset --out " + path("d") + " --units auto", &error), error,
                     "error: --units: expected m or mm for the output, got 'auto'");
  expect_usage_error(run("synth dataset --out " + path("d") + " --gait gallop", &error), error,
                     "error: --gait, --gaits-file: need --foreign");
  EXPECT_FALSE(std::filesystem::exists(path("o")));
  EXPECT_FALSE(std::filesystem::exists(path("d")));
}

TEST_F(UsageErrors, BadInputIsAnErrorNotAUsageError) {
  std::string error;
  EXPECT_EQ(run("clean " + path("missing.ply") + " --out " + path("o.ply"), &error), 1) << error;
  EXPECT_EQ(error, "error: " + path("missing.ply") + ": no such file\n");
}

}  // namespace
}  // namespace varen::testing

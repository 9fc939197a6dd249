// `varen synth capture` end to end: same seed same bytes, millimetre output, one-line errors.

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>

#include "simulator/synth_test_horse.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status;
  std::string output;
};

CliRun run_cli(const std::string& arguments, const fs::path& log) {
  const std::string command = std::string(VAREN_CLI) + " " + arguments + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(log.string())};
}

class SynthCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("varen-synth-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    model::write_mesh_ply((dir_ / "horse.ply").string(), testing::make_capsule_horse().mesh);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun capture(const std::string& out, const std::string& extra) {
    return run_cli("synth capture --mesh " + (dir_ / "horse.ply").string() + " --out " + (dir_ / out).string() +
                       " --image-width 96 --image-height 72 --threads 2 " + extra,
                   dir_ / (out + ".log"));
  }

  fs::path dir_;
};

TEST_F(SynthCli, SameSeedSameBytesAndMillimetresAreAThousandTimesMetres) {
  ASSERT_EQ(capture("a", "--seed 5").status, 0);
  ASSERT_EQ(capture("b", "--seed 5").status, 0);
  ASSERT_EQ(capture("mm", "--seed 5 --units mm").status, 0);
  for (const char* file : {"horse.ply", "ground-truth/horse.labels.npy", "ground-truth/horse.horse_faces.npy",
                           "ground-truth/horse.mesh.ply", "ground-truth/horse.capture.json"}) {
    ASSERT_TRUE(fs::exists(dir_ / "a" / file)) << file;
    EXPECT_EQ(read_file((dir_ / "a" / file).string()), read_file((dir_ / "b" / file).string())) << file;
  }
  const Eigen::MatrixX3d metres = model::read_mesh((dir_ / "a" / "horse.ply").string()).vertices;
  const Eigen::MatrixX3d millimetres = model::read_mesh((dir_ / "mm" / "horse.ply").string()).vertices;
  ASSERT_EQ(metres.rows(), millimetres.rows());
  ASSERT_GT(metres.rows(), 1000);
  // Float storage: relative rounding below 6e-8 of coordinates up to ~3 m.
  EXPECT_LT((millimetres - 1000.0 * metres).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(read_file((dir_ / "a" / "ground-truth/horse.labels.npy").string()),
            read_file((dir_ / "mm" / "ground-truth/horse.labels.npy").string()));
}

TEST_F(SynthCli, BadUnitsAndPartsWithoutAModelAreOneLineErrors) {
  const CliRun units = capture("u", "--units auto");
  EXPECT_EQ(units.status, 2);  // A flag value the command cannot use: a usage error.
  EXPECT_NE(units.output.find("error: --units"), std::string::npos) << units.output;
  EXPECT_FALSE(fs::exists(dir_ / "u" / "horse.ply"));
  const CliRun part = capture("p", "--remove-part Head --model " + (dir_ / "missing.npz").string());
  EXPECT_EQ(part.status, 1);
  EXPECT_EQ(part.output.rfind("error: ", 0), 0u) << part.output;
  EXPECT_FALSE(fs::exists(dir_ / "p" / "horse.ply"));
}

}  // namespace
}  // namespace varen::tools

// The registration targets measured on the example dataset (tools/scripts/make-example-data.sh:
// 2 simulated default horses, a prototype scan with landmarks and one 8-frame sequence each, ground
// truth beside it) through the CLI the README's main job runs: varen clean, varen fit, varen track.
// Prints the per-frame table of docs/BENCHMARKS.md "Registration" (vertex error against the true
// meshes, ears and tail left out by share/configs/vertex_error.json) and asserts the targets per
// horse. About 10 minutes on the shared 2-core VM.
// Run: build/tests/varen_slow_tests --gtest_filter=SlowRegistrationExample.*

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "varen/model/io/mesh_io.h"
#include "varen/model/io/model_files.h"
#include "varen/model/io/params_io.h"
#include "varen/registration/vertex_error.h"

namespace varen::registration {
namespace {

namespace fs = std::filesystem;

void run(const std::string& args) {
  const std::string command = std::string(VAREN_CLI) + " " + args + " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

double error_mm(const model::BodyModel& model, const VertexErrorConfig& config, const std::string& params,
                const std::string& truth_mesh) {
  return vertex_error(model, model::read_params(params, model), model::read_mesh(truth_mesh).vertices, config).mean;
}

TEST(SlowRegistrationExample, PrototypeFitsAndTrackingMeetTheIssueTargets) {
  const fs::path examples = fs::path(VAREN_BINARY_DIR) / "examples/horses";
  const std::string model_path = (fs::path(VAREN_BINARY_DIR) / "share/models/horse-default/model.npz").string();
  if (!fs::exists(examples / "ground-truth") || !fs::exists(model_path))
    GTEST_SKIP() << "needs the default model and the example dataset (tools/setup.sh)";
  const model::BodyModel model = model::load_model(model_path);
  const VertexErrorConfig config = read_vertex_error_config(shipped_vertex_error_config_path(), model);
  const fs::path out = fs::temp_directory_path() / "varen_slow_registration_example";
  fs::remove_all(out);
  for (const std::string horse : {"horse_000", "horse_001"}) {
    const fs::path raw = examples / horse, truth = examples / "ground-truth" / horse, work = out / horse;
    fs::create_directories(work / "clean");
    const std::string common = " --model " + model_path + " --threads 2";
    run("clean " + (raw / "prototype/scan.ply").string() + " --out " + (work / "prototype.ply").string() +
        " --units mm");
    run("fit " + (work / "prototype.ply").string() + " --landmarks " +
        (raw / "prototype/scan.landmarks.json").string() + " --out " + (work / "fit").string() + common);
    const double prototype_error = error_mm(model, config, (work / "fit/prototype.params.json").string(),
                                            (truth / "prototype/scan.mesh.ply").string());
    std::printf("| %s | prototype | %.2f |\n", horse.c_str(), prototype_error);
    EXPECT_LE(prototype_error, 8.0) << horse;

    const fs::path sequence = *fs::directory_iterator(raw / "sequences");
    const std::string name = sequence.filename().string();
    std::string frames;
    for (int f = 0; f < 8; ++f) frames += " " + (sequence / ("frame_00000" + std::to_string(f) + ".ply")).string();
    run("clean" + frames + " --out " + (work / "clean").string() + " --units mm");
    run("track " + (work / "clean").string() + " --prototype " + (work / "fit/prototype.params.json").string() +
        " --landmarks " + (sequence / "landmarks.json").string() + " --out " + (work / "track").string() + common);
    double tracking_sum = 0.0;
    for (int f = 0; f < 8; ++f) {
      const std::string stem = "frame_00000" + std::to_string(f);
      const double error = error_mm(model, config, (work / "track" / (stem + ".params.json")).string(),
                                    (truth / "sequences" / name / (stem + ".mesh.ply")).string());
      std::printf("| %s | %s %s | %.2f |\n", horse.c_str(), name.c_str(), stem.c_str(), error);
      EXPECT_LE(error, 15.0) << horse << " " << stem;
      tracking_sum += error;
    }
    // The issue's tracking target holds per sequence, not only over the dataset: a horse tracked
    // badly must not hide behind one tracked well.
    std::printf("| %s | tracking mean | %.2f |\n", horse.c_str(), tracking_sum / 8.0);
    EXPECT_LE(tracking_sum / 8.0, 6.0) << horse;
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace varen::registration

// `varen register` on the shipped example dataset (tools/make-example-data.sh: 2 horses, one
// 8-frame sequence each, millimetre scans) with the default model and the shipped configs:
// every frame registers, and each tracked frame is within issue 7's per-frame bound of the
// simulator's ground-truth mesh. Minutes, hence the `slow` label.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/cli_run.h"
#include "varen/model/atomic_file.h"
#include "varen/model/mesh_io.h"
#include "varen/model/model_files.h"
#include "varen/model/params_io.h"
#include "varen/model/evaluate.h"
#include "varen/registration/vertex_error.h"

namespace varen {
namespace {

namespace fs = std::filesystem;

TEST(SlowBatchRegister, TheExampleDatasetRegistersWithinFifteenMillimetresPerFrame) {
  const fs::path dataset = fs::path(VAREN_BINARY_DIR) / "examples" / "horses";
  const fs::path model_path = fs::path(VAREN_BINARY_DIR) / "share" / "models" / "horse-default" / "model.npz";
  if (!fs::is_directory(dataset) || !fs::is_regular_file(model_path)) GTEST_SKIP() << "run tools/setup.sh first";
  const fs::path out = fs::temp_directory_path() / ("varen-slow-batch-" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  std::string error;
  ASSERT_EQ(testing::run_varen("register " + dataset.string() + " --out " + (out / "out").string() + " --model " +
                                   model_path.string() + " --jobs 2 --quiet",
                               out, &error),
            0)
      << error;
  const nlohmann::json summary = nlohmann::json::parse(read_file((out / "out" / "summary.json").string()));
  EXPECT_EQ(summary["counts"]["frames"], 16);
  EXPECT_EQ(summary["counts"]["frames_ok"], 16) << summary["failures"].dump();

  const model::BodyModel model = model::load_model(model_path.string());
  const registration::VertexErrorConfig excluded =
      registration::read_vertex_error_config(registration::shipped_vertex_error_config_path(), model);
  for (const auto& horse : {std::string("horse_000"), std::string("horse_001")}) {
    for (const auto& sequence : fs::directory_iterator(dataset / horse / "sequences")) {
      for (int f = 0; f < 8; ++f) {
        char frame[32];
        std::snprintf(frame, sizeof frame, "frame_%06d", f);
        const fs::path truth = dataset / "ground-truth" / horse / "sequences" / sequence.path().filename() /
                               (std::string(frame) + ".mesh.ply");
        const model::Params fitted = model::read_params(
            (out / "out" / horse / "sequences" / sequence.path().filename() / frame / "params.json").string(), model);
        const registration::DistanceStats error_mm =
            registration::vertex_error(model, fitted, model::read_mesh(truth.string()).vertices, excluded);
        EXPECT_LT(error_mm.mean, 15.0) << horse << "/" << frame;
      }
    }
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace varen

// `varen synth dataset --foreign` end to end: the layout `varen register` reads, ground truth in
// the horse's own topology, one-line errors for bad flags.

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/cli_run.h"
#include "support/default_horse.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/registration/landmarks.h"
#include "varen/tools/batch/dataset_layout.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

class ForeignDatasetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("varen-foreign-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    model_ = testing::built_default_horse_path();
  }
  void TearDown() override { fs::remove_all(dir_); }

  int run(const std::string& out, const std::string& extra, std::string* error = nullptr) {
    return testing::run_varen("synth dataset --foreign --model " + model_ + " --out " + (dir_ / out).string() +
                                  " --vertices 1500 --points-per-frame 6000 --threads 2 " + extra,
                              dir_, error);
  }

  fs::path dir_;
  std::string model_;
};

TEST_F(ForeignDatasetCli, OneHorseTwoFramesWritesTheLayoutRegisterReads) {
  ASSERT_EQ(run("a", "--horses 1 --frames 2 --gait gallop --seed 4"), 0) << read_file((dir_ / "stderr.txt").string());
  const DatasetLayout layout = read_dataset_layout((dir_ / "a").string());
  ASSERT_EQ(layout.horses.size(), 1u);
  const DatasetHorse& horse = layout.horses[0];
  EXPECT_FALSE(horse.prototype_scan.empty());
  ASSERT_FALSE(horse.prototype_landmarks.empty());
  ASSERT_EQ(horse.sequences.size(), 1u);
  EXPECT_EQ(horse.sequences[0].name, "gallop");
  EXPECT_EQ(horse.sequences[0].frames.size(), 2u);
  EXPECT_FALSE(horse.sequences[0].landmarks_path.empty());

  // The landmarks are the default model's names, readable against the model.
  const model::BodyModel& model = testing::built_default_horse();
  const registration::Landmarks landmarks = registration::read_landmarks(horse.prototype_landmarks, &model);
  EXPECT_EQ(landmarks.size(), model.landmarks.size());

  // Ground truth in the horse's own topology, one topology along the sequence.
  const fs::path truth = dir_ / "a" / "ground-truth" / "horse_000";
  const model::TriangleMesh prototype = model::read_mesh((truth / "prototype" / "scan.mesh.ply").string());
  const model::TriangleMesh frame0 = model::read_mesh((truth / "sequences/gallop/frame_000000.mesh.ply").string());
  const model::TriangleMesh frame1 = model::read_mesh((truth / "sequences/gallop/frame_000001.mesh.ply").string());
  EXPECT_NE(prototype.vertices.rows(), model.num_vertices());
  EXPECT_EQ(frame0.vertices.rows(), prototype.vertices.rows());
  EXPECT_EQ(frame0.faces, frame1.faces);
  EXPECT_GT((frame0.vertices - frame1.vertices).cwiseAbs().maxCoeff(), 0.05);  // The gallop moves.
  // One height for the sequence: its lowest point over both frames is on the floor, and the
  // frame whose hooves are higher floats instead of dropping onto it.
  std::vector<double> lowest;
  for (const model::TriangleMesh* frame : {&frame0, &frame1}) {
    const std::string stem = frame == &frame0 ? "frame_000000" : "frame_000001";
    const nlohmann::json floor =
        nlohmann::json::parse(read_file((truth / "sequences/gallop" / (stem + ".capture.json")).string()))["floor"];
    const Eigen::Vector3d normal(floor["normal"][0], floor["normal"][1], floor["normal"][2]);
    const Eigen::Vector3d centre(floor["center"][0], floor["center"][1], floor["center"][2]);
    lowest.push_back(((frame->vertices.rowwise() - centre.transpose()) * normal).minCoeff());
  }
  EXPECT_NEAR(std::min(lowest[0], lowest[1]), 0.0, 1e-4);
  EXPECT_GT(std::max(lowest[0], lowest[1]), 0.005);
  for (const char* file : {"sequences/gallop/frame_000001.landmarks.json", "sequences/gallop/frame_000001.pose.json",
                           "prototype/scan.labels.npy", "horse.json", "rest.mesh.ply"}) {
    EXPECT_TRUE(fs::exists(truth / file)) << file;
  }
  const nlohmann::json dataset = nlohmann::json::parse(read_file((dir_ / "a/ground-truth/dataset.json").string()));
  EXPECT_EQ(dataset.at("generator"), "foreign");
  EXPECT_EQ(dataset.at("seed"), 4);
  EXPECT_TRUE(dataset.at("horses").at("horse_000").at("anatomy").contains("neck_length"));
}

TEST_F(ForeignDatasetCli, UnknownGaitAndZeroHorsesAreOneLineErrors) {
  std::string error;
  EXPECT_EQ(run("g", "--horses 1 --frames 2 --gait pace", &error), 1);
  EXPECT_EQ(error.rfind("error: --gait: unknown gait 'pace'", 0), 0u) << error;
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
  EXPECT_NE(run("z", "--horses 0", &error), 0);
  EXPECT_NE(error.find("--horses"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir_ / "g" / "horse_000"));
}

}  // namespace
}  // namespace varen::tools

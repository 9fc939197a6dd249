// `varen track` and `varen register` share the one sequence loop (registration/tracking.h): from
// the same prototype on the same cleaned frames they must write the same params, bit for bit.
// The raw frames are given normals first, so the cleaned clouds `varen clean` writes (float PLY)
// are exactly the clouds the batch fits in memory: the cleaning keeps a scan's own normals and
// picks points without moving them.

#include <gtest/gtest.h>

#include "batch/batch_fixture.h"
#include "varen/cleaning/normal_estimation.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/io/params_io.h"
#include "varen/tools/batch/dataset_layout.h"

namespace varen::tools {
namespace {

using testing::batch_fixture;
using testing::BatchScratch;
using testing::run_varen_process;
namespace batch_fs = std::filesystem;

// `from` written to `to` with normals estimated from its own points.
void copy_with_normals(const std::string& from, const std::string& to) {
  model::PointCloud scan = cleaning::read_point_cloud(from, model::Units::Metres);
  scan.normals = cleaning::estimate_normals(scan, scan, {}, 2);
  batch_fs::create_directories(batch_fs::path(to).parent_path());
  cleaning::write_point_cloud(to, scan);
}

void copy_file(const std::string& from, const std::string& to) {
  batch_fs::create_directories(batch_fs::path(to).parent_path());
  batch_fs::copy_file(from, to);
}

TEST(TrackAndRegister, WriteTheSameParamsForTheSameSequence) {
  const testing::BatchFixture& fixture = batch_fixture();
  BatchScratch scratch("parity");
  const DatasetLayout layout = read_dataset_layout(fixture.dataset);
  ASSERT_FALSE(layout.horses.empty());
  const DatasetHorse& horse = layout.horses.front();
  ASSERT_FALSE(horse.sequences.empty());
  const DatasetSequence& sequence = horse.sequences.front();

  // A dataset of the first horse and its first sequence, every scan with normals.
  const batch_fs::path dataset = scratch.file("dataset");
  const batch_fs::path prototype_dir = dataset / horse.name / "prototype";
  const batch_fs::path prototype_scan = prototype_dir / batch_fs::path(horse.prototype_scan).filename();
  copy_with_normals(horse.prototype_scan, prototype_scan.string());
  if (!horse.prototype_landmarks.empty())
    copy_file(horse.prototype_landmarks,
              (prototype_dir / batch_fs::path(horse.prototype_landmarks).filename()).string());
  const batch_fs::path sequence_dir = dataset / horse.name / "sequences" / sequence.name;
  std::vector<std::string> frames;
  for (const DatasetFrame& frame : sequence.frames) {
    frames.push_back((sequence_dir / (frame.name + ".ply")).string());
    copy_with_normals(frame.path, frames.back());
  }
  ASSERT_FALSE(sequence.landmarks_path.empty());
  const std::string landmarks = (sequence_dir / "landmarks.json").string();
  copy_file(sequence.landmarks_path, landmarks);

  const std::string out = scratch.file("register");
  const std::string register_log = scratch.file("register.txt");
  ASSERT_EQ(run_varen_process({"register", dataset.string(), "--out", out, "--model", fixture.model_path, "--config",
                               fixture.config_path, "--threads", "1", "--jobs", "1"},
                              register_log),
            0)
      << read_file(register_log);

  // The batch's cleaning (scan_points 1000, seed 0) and its tracking schedule, through the CLI.
  const std::string cleaned = scratch.file("clean");
  std::vector<std::string> clean_arguments = {"clean"};
  clean_arguments.insert(clean_arguments.end(), frames.begin(), frames.end());
  for (const char* argument : {"--out", cleaned.c_str(), "--points", "1000", "--seed", "0", "--threads", "1"})
    clean_arguments.push_back(argument);
  const std::string clean_log = scratch.file("clean.txt");
  ASSERT_EQ(run_varen_process(clean_arguments, clean_log), 0) << read_file(clean_log);
  const std::string tracked = scratch.file("track");
  const std::string track_log = scratch.file("track.txt");
  const std::string prototype_params = out + "/" + horse.name + "/prototype/params.json";
  ASSERT_EQ(run_varen_process({"track", cleaned, "--prototype", prototype_params, "--landmarks", landmarks, "--config",
                               std::string(VAREN_SOURCE_DIR) + "/share/configs/tracking.json", "--out", tracked,
                               "--model", fixture.model_path, "--threads", "1"},
                              track_log),
            0)
      << read_file(track_log);

  for (const DatasetFrame& frame : sequence.frames) {
    const std::string batch_params =
        out + "/" + horse.name + "/sequences/" + sequence.name + "/" + frame.name + "/params.json";
    ASSERT_TRUE(batch_fs::exists(batch_params)) << frame.name << " failed in the batch: " << read_file(register_log);
    const model::Params batch = model::read_params(batch_params, fixture.model);
    const model::Params track = model::read_params(tracked + "/" + frame.name + ".params.json", fixture.model);
    EXPECT_EQ(batch.betas, track.betas) << frame.name;
    EXPECT_EQ(batch.global_orient, track.global_orient) << frame.name;
    EXPECT_EQ(batch.transl, track.transl) << frame.name;
    EXPECT_EQ(batch.body_pose, track.body_pose) << frame.name;
  }
}

}  // namespace
}  // namespace varen::tools

// `varen register --resume` over an out folder seeded from the reference run (reference_run.h)
// after one input of the dataset changed: exactly the items of that input (and the frames tracked
// from them) are recomputed, and summary.json names each with its reason. The datasets hold one
// horse, or only its prototype, so each run recomputes a few items.

#include <gtest/gtest.h>

#include "batch/batch_fixture.h"
#include "batch/reference_run.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/params_io.h"
#include "varen/registration/landmarks.h"
#include "varen/tools/batch/dataset_layout.h"

namespace varen::tools {
namespace {

namespace batch_fs = std::filesystem;
using testing::batch_fixture;
using testing::BatchScratch;
using testing::kFrames;
using testing::read_json;
using testing::reference_out;
using testing::register_arguments;
using testing::run_varen_process;
using testing::with;

// {item: reason} of summary.json "recomputed", in its order.
std::vector<std::pair<std::string, std::string>> recomputed(const nlohmann::json& summary) {
  std::vector<std::pair<std::string, std::string>> items;
  for (const nlohmann::json& item : summary.at("recomputed"))
    items.emplace_back(item.at("item").get<std::string>(), item.at("reason").get<std::string>());
  return items;
}

using Recomputed = std::vector<std::pair<std::string, std::string>>;

// The fixture's first horse alone (without its sequences when `prototype_only`), in `dataset`,
// and the reference's outputs of that horse in `out`.
struct OneHorse {
  std::string dataset, out;
  DatasetHorse horse;             // As read from `dataset`.
  std::string seq_item, seq_out;  // "<horse>/<seq>" and its folder under `out`, of its first sequence.
};

OneHorse one_horse(const testing::DatasetCopy& copy, bool prototype_only) {
  OneHorse run{copy.dataset, copy.out, {}, {}, {}};
  const DatasetLayout layout = read_dataset_layout(copy.dataset);
  for (size_t h = 1; h < layout.horses.size(); ++h) batch_fs::remove_all(copy.dataset + "/" + layout.horses[h].name);
  const std::string horse = layout.horses[0].name;
  if (prototype_only) batch_fs::remove_all(copy.dataset + "/" + horse + "/sequences");
  batch_fs::create_directories(copy.out);
  batch_fs::copy(reference_out() + "/" + horse, copy.out + "/" + horse, batch_fs::copy_options::recursive);
  run.horse = read_dataset_layout(copy.dataset).horses.at(0);
  if (!prototype_only) {
    run.seq_item = run.horse.sequences.at(0).key();
    run.seq_out = copy.out + "/" + horse + "/sequences/" + run.horse.sequences[0].name;
  }
  return run;
}

// Runs `varen register --resume` of `run`; returns its summary.json.
nlohmann::json resume(const OneHorse& run, const BatchScratch& scratch, const std::string& tag) {
  const std::string log = scratch.file(tag + ".txt");
  EXPECT_EQ(run_varen_process(with(register_arguments(run.dataset, run.out), {"--resume"}), log), 0) << read_file(log);
  return read_json(run.out + "/summary.json");
}

TEST(BatchResume, AChangedScanRecomputesItsFrameAndTheFramesTrackedFromIt) {
  BatchScratch scratch("scan");
  const OneHorse run = one_horse(testing::moved_dataset_copy(scratch), false);
  // The scan 0.1 % larger: about a millimetre on this horse, a valid scan of other content.
  const std::string scan = run.horse.sequences[0].frames[1].path;
  model::PointCloud cloud = cleaning::read_point_cloud(scan, model::Units::Metres);
  cloud.points *= 1.001;
  cleaning::write_point_cloud_ply(scan, cloud);
  const nlohmann::json summary = resume(run, scratch, "resume");
  EXPECT_EQ(recomputed(summary), (Recomputed{{run.seq_item + "/" + kFrames[1], "scan changed"},
                                             {run.seq_item + "/" + kFrames[2], "start changed"}}));
  EXPECT_EQ(summary["counts"]["frames_resumed"], 1);
  EXPECT_NE(read_file(run.seq_out + "/" + kFrames[1] + "/params.json"),
            read_file(reference_out() + "/" + run.horse.name + "/sequences/" + run.horse.sequences[0].name + "/" +
                      kFrames[1] + "/params.json"));
}

TEST(BatchResume, MovingAPrototypeLandmarkRecomputesThePrototypeAndReformattingDoesNot) {
  BatchScratch scratch("prototype-landmarks");
  const OneHorse run = one_horse(testing::moved_dataset_copy(scratch), true);
  const std::string path = run.horse.prototype_landmarks;
  ASSERT_FALSE(path.empty());
  // The same values in other JSON text: not a change.
  write_file_atomically(path, read_json(path).dump(4));
  EXPECT_EQ(recomputed(resume(run, scratch, "reformatted")), Recomputed{});
  registration::Landmarks landmarks = registration::read_landmarks(path);
  landmarks.begin()->second.x() += 0.5;
  registration::write_landmarks(path, landmarks);
  EXPECT_EQ(recomputed(resume(run, scratch, "moved")),
            (Recomputed{{run.horse.name + "/prototype", "landmarks changed"}}));
}

TEST(BatchResume, MovingAFramesLandmarkRecomputesThatFrame) {
  BatchScratch scratch("frame-landmarks");
  const OneHorse run = one_horse(testing::moved_dataset_copy(scratch), false);
  const std::string path = run.horse.sequences[0].landmarks_path;
  ASSERT_FALSE(path.empty());
  std::map<std::string, registration::Landmarks> frames = registration::read_sequence_landmarks(path);
  frames.at(kFrames[2]).begin()->second.y() += 0.5;
  registration::write_sequence_landmarks(path, frames);
  const nlohmann::json summary = resume(run, scratch, "resume");
  EXPECT_EQ(recomputed(summary), (Recomputed{{run.seq_item + "/" + kFrames[2], "landmarks changed"}}));
  EXPECT_EQ(summary["counts"]["frames_resumed"], 2);
}

TEST(BatchResume, ARefittedPrototypeRecomputesItsSequencesFrames) {
  BatchScratch scratch("refit");
  const OneHorse run = one_horse(testing::moved_dataset_copy(scratch), false);
  // The prototype's outputs stand for another fit of it (valid, of the same inputs).
  const std::string params_path = run.out + "/" + run.horse.name + "/prototype/params.json";
  model::Params params = model::read_params(params_path, batch_fixture().model);
  params.transl.x() += 0.01;
  model::write_params(params_path, params, batch_fixture().model);
  const nlohmann::json summary = resume(run, scratch, "resume");
  Recomputed expected;
  for (const char* frame : kFrames) expected.emplace_back(run.seq_item + "/" + frame, "prototype changed");
  EXPECT_EQ(recomputed(summary), expected);
  EXPECT_EQ(summary["counts"]["frames_resumed"], 0);
}

TEST(BatchResume, AnOutFolderOfAnotherDatasetIsRecomputed) {
  BatchScratch scratch("other-dataset");
  // The same scans at another place relative to the out folder: another dataset for the run.
  testing::DatasetCopy copy = testing::moved_dataset_copy(scratch);
  const std::string other = scratch.file("other-dataset");
  batch_fs::rename(copy.dataset, other);
  copy.dataset = other;
  const OneHorse run = one_horse(copy, true);
  EXPECT_EQ(recomputed(resume(run, scratch, "resume")),
            (Recomputed{{run.horse.name + "/prototype", "dataset path changed"}}));
}

// A frame that fails after its fit (its model.ply cannot be written: a folder is in the way)
// keeps its "fit" metrics, but its summary.csv row has no distances.
TEST(BatchResume, AFrameThatFailedAfterItsFitHasNoDistancesInSummaryCsv) {
  BatchScratch scratch("failed-csv");
  const OneHorse run = one_horse(testing::moved_dataset_copy(scratch), false);
  const std::string frame_out = run.seq_out + "/" + kFrames[2];
  batch_fs::remove(frame_out + "/metrics.json");
  batch_fs::remove(frame_out + "/model.ply");
  batch_fs::create_directories(frame_out + "/model.ply");
  write_file_atomically(frame_out + "/model.ply/in-the-way", "x");
  const std::string log = scratch.file("resume.txt");
  run_varen_process(with(register_arguments(run.dataset, run.out), {"--resume"}), log);
  const nlohmann::json summary = read_json(run.out + "/summary.json");
  ASSERT_EQ(summary["failures"].size(), 1u) << summary.dump(2);
  EXPECT_EQ(summary["failures"][0]["item"], run.seq_item + "/" + kFrames[2]);
  // A frame without earlier outputs is not listed.
  EXPECT_EQ(recomputed(summary), Recomputed{});
  const nlohmann::json metrics = read_json(frame_out + "/metrics.json");
  EXPECT_EQ(metrics["status"], "failed");
  EXPECT_TRUE(metrics.contains("fit")) << metrics.dump(2);

  // frame,status,reason,flags,exported,4 distances,seconds,withheld: the last 6 cells of the row
  // (the reason, which may hold quoted commas, comes before them).
  const std::string csv = read_file(run.seq_out + "/summary.csv");
  const size_t start = csv.find(std::string(kFrames[2]) + ",failed,");
  ASSERT_NE(start, std::string::npos) << csv;
  const std::string row = csv.substr(start, csv.find('\n', start) - start);
  std::vector<std::string> cells;
  size_t end = row.size();
  for (int i = 0; i < 6; ++i) {
    const size_t comma = row.rfind(',', end - 1);
    cells.insert(cells.begin(), row.substr(comma + 1, end - comma - 1));
    end = comma;
  }
  EXPECT_EQ(cells[0], "") << row;
  EXPECT_EQ(cells[1], "") << row;
  EXPECT_EQ(cells[2], "") << row;
  EXPECT_EQ(cells[3], "") << row;
  EXPECT_NE(cells[4], "") << row;  // The seconds the frame took.
  EXPECT_EQ(cells[5], "") << row;
}

}  // namespace
}  // namespace varen::tools

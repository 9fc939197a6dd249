// `varen register` end to end on the tiny simulated dataset of batch_fixture.h: accuracy against
// the simulator's ground truth, kill-and-resume equality, shards, bad frames.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <set>
#include <sstream>
#include <thread>

#include "tools/batch_fixture.h"
#include "varen/model/atomic_file.h"
#include "varen/model/evaluate.h"
#include "varen/model/npz.h"
#include "varen/model/mesh_io.h"
#include "varen/model/params_io.h"
#include "varen/tools/batch_register.h"

namespace varen::tools {
namespace {

using testing::batch_fixture;
using testing::BatchScratch;
namespace batch_fs = std::filesystem;
using testing::run_varen_process;

const char* const kFrames[] = {"frame_000000", "frame_000001", "frame_000002"};

// Every item folder of a finished run over the fixture: "<horse>/prototype", "<horse>/sequences/<seq>/<frame>".
std::vector<std::string> item_dirs() {
  std::vector<std::string> items;
  for (const DatasetHorse& horse : read_dataset_layout(batch_fixture().dataset).horses) {
    items.push_back(horse.name + "/prototype");
    for (const DatasetSequence& sequence : horse.sequences)
      for (const DatasetFrame& frame : sequence.frames)
        items.push_back(horse.name + "/sequences/" + sequence.name + "/" + frame.name);
  }
  return items;
}

std::vector<std::string> register_arguments(const std::string& dataset, const std::string& out) {
  const testing::BatchFixture& fixture = batch_fixture();
  return {"register", dataset, "--out", out, "--model", fixture.model_path, "--config", fixture.config_path,
          "--threads", "2", "--jobs", "2"};
}

std::vector<std::string> with(std::vector<std::string> arguments, const std::vector<std::string>& more) {
  arguments.insert(arguments.end(), more.begin(), more.end());
  return arguments;
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_file(path)); }

// The reference run, uninterrupted, shared by the tests that compare against it.
const std::string& reference_out() {
  static BatchScratch scratch("reference");
  static const std::string out = [] {
    const std::string path = scratch.file("out");
    const int status = run_varen_process(register_arguments(batch_fixture().dataset, path), scratch.file("log.txt"));
    EXPECT_EQ(status, 0) << read_file(scratch.file("log.txt"));
    return path;
  }();
  return out;
}

// Mean distance between the posed joints of two parameter sets (millimetres). Joints, not
// vertices: the capsule horse's limbs are round, so a twist about a bone moves its vertices but
// not its surface, and no scan can see it.
double mean_joint_error_mm(const model::BodyModel& model, const model::Params& a, const model::Params& b) {
  const Eigen::MatrixX3d ja = model::evaluate(model, a).joints, jb = model::evaluate(model, b).joints;
  return 1000.0 * (ja - jb).rowwise().norm().mean();
}

TEST(BatchRegister, RegistersEveryFrameNearTheGroundTruthJoints) {
  const testing::BatchFixture& fixture = batch_fixture();
  const std::string& out = reference_out();
  const nlohmann::json summary = read_json(out + "/summary.json");
  EXPECT_EQ(summary["counts"]["frames"], 6);
  EXPECT_EQ(summary["counts"]["frames_ok"], 6);
  EXPECT_EQ(summary["counts"]["prototypes_ok"], 2);
  EXPECT_TRUE(summary["failures"].empty()) << summary["failures"].dump();
  EXPECT_EQ(summary["model"]["crc32"].get<std::string>().size(), 8u);
  bool noted_ground_truth = false;
  for (const auto& note : summary["notes"]) noted_ground_truth |= note.get<std::string>().find("ground-truth") != std::string::npos;
  EXPECT_TRUE(noted_ground_truth);

  // This checks the pipeline lands every fit in the right basin, not the fits' precision (the
  // registration tests own that): a fit left at the prototype's placement (sequences move the
  // horse by up to 0.3 m), flipped, or with a leg on the wrong side is off by 100 mm or more; the
  // short schedule on 1000 points lands 20-48 mm from the true joints (measured; the tail and the
  // shape take the rest). 60 mm separates the two.
  const std::string truth = fixture.dataset + "/ground-truth";
  int exported = 0;
  for (const DatasetHorse& horse : read_dataset_layout(fixture.dataset).horses) {
    const model::Params fitted = model::read_params(out + "/" + horse.name + "/prototype/params.json", fixture.model);
    const model::Params expected = model::read_params(truth + "/" + horse.name + "/prototype/scan.params.json", fixture.model);
    EXPECT_LT(mean_joint_error_mm(fixture.model, fitted, expected), 60.0) << horse.name;
    for (const DatasetSequence& sequence : horse.sequences) {
      const std::string seq_out = out + "/" + horse.name + "/sequences/" + sequence.name;
      std::vector<std::string> expected_export;
      for (const char* frame : kFrames) {
        const model::Params tracked = model::read_params(seq_out + "/" + frame + "/params.json", fixture.model);
        const model::Params gt = model::read_params(
            truth + "/" + horse.name + "/sequences/" + sequence.name + "/" + frame + ".params.json", fixture.model);
        EXPECT_LT(mean_joint_error_mm(fixture.model, tracked, gt), 60.0) << sequence.key() << "/" << frame;
        // Tracking keeps the prototype's shape.
        EXPECT_EQ(tracked.betas, fitted.betas);
        const nlohmann::json metrics = read_json(seq_out + "/" + frame + "/metrics.json");
        EXPECT_EQ(metrics["status"], "ok");
        EXPECT_LT(metrics["fit"]["scan_to_mesh_mm"]["median"].get<double>(), 10.0);
        // Every tracked frame is refined: the refined mesh is in the model's vertex order and
        // sits closer to the scan than the model fit it started from.
        EXPECT_EQ(model::read_mesh(seq_out + "/" + frame + "/refined.ply").num_vertices(), fixture.model.num_vertices());
        EXPECT_LT(metrics["refine"]["scan_to_mesh_mm"]["mean"].get<double>(),
                  metrics["fit"]["scan_to_mesh_mm"]["mean"].get<double>());
        // The short schedule leaves the head of some frames centimetres off (the quality flag
        // then fires: measured head coverage 0.004-0.19, legs 0.54-0.93), so the export holds
        // exactly the frames without the flag.
        const bool missing_part = metrics["refine"]["quality"]["missing_part"].get<bool>();
        bool flagged = false;
        for (const auto& flag : metrics["flags"]) flagged |= flag["name"] == "missing_part";
        EXPECT_EQ(flagged, missing_part);
        if (!missing_part) expected_export.push_back(frame);
      }
      const std::map<std::string, NdArray> arrays = read_npz(seq_out + "/alignments.npz");
      EXPECT_EQ(arrays.at("frame_names").to_strings(), expected_export);
      EXPECT_EQ(arrays.at("scan_points").shape,
                (std::vector<std::int64_t>{static_cast<std::int64_t>(expected_export.size()), 1000, 3}));
      exported += static_cast<int>(expected_export.size());
      const std::string csv = read_file(seq_out + "/summary.csv");
      EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
    }
  }
  EXPECT_EQ(summary["counts"]["frames_exported"], exported);
}

// Waits until `count` tracked frames of the run in `out` are complete, then SIGKILLs it.
void kill_after_frames(pid_t pid, const std::string& out, int count) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    int done = 0;
    if (batch_fs::exists(out))
      for (const auto& entry : batch_fs::recursive_directory_iterator(out))
        done += entry.path().filename() == "metrics.json" && entry.path().parent_path().filename().string().rfind("frame_", 0) == 0;
    if (done >= count) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
}

TEST(BatchRegister, AKilledRunResumedGivesTheSameParamsBytes) {
  BatchScratch scratch("kill");
  const std::string out = scratch.file("out");
  const std::vector<std::string> arguments = register_arguments(batch_fixture().dataset, out);
  const int killed = run_varen_process(arguments, scratch.file("killed.txt"), [&](pid_t pid) { kill_after_frames(pid, out, 2); });
  ASSERT_EQ(killed, -SIGKILL) << "the run ended before it could be killed: " << read_file(scratch.file("killed.txt"));
  EXPECT_FALSE(batch_fs::exists(out + "/summary.json"));
  ASSERT_EQ(run_varen_process(with(arguments, {"--resume"}), scratch.file("resumed.txt")), 0) << read_file(scratch.file("resumed.txt"));

  const nlohmann::json summary = read_json(out + "/summary.json");
  EXPECT_GE(summary["counts"]["frames_resumed"].get<int>(), 2);
  EXPECT_EQ(summary["counts"]["frames_ok"], 6);
  for (const std::string& item : item_dirs()) {
    EXPECT_EQ(read_file(out + "/" + item + "/params.json"), read_file(reference_out() + "/" + item + "/params.json")) << item;
    EXPECT_EQ(read_file(out + "/" + item + "/scan.ply"), read_file(reference_out() + "/" + item + "/scan.ply")) << item;
  }
  for (const auto& entry : batch_fs::recursive_directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST(BatchRegister, TwoShardsIntoOneFolderDoTheWholeRunOnce) {
  BatchScratch scratch("shards");
  const std::string out = scratch.file("out");
  const std::vector<std::string> arguments = register_arguments(batch_fixture().dataset, out);
  ASSERT_EQ(run_varen_process(with(arguments, {"--shard", "0/2"}), scratch.file("0.txt")), 0) << read_file(scratch.file("0.txt"));
  ASSERT_EQ(run_varen_process(with(arguments, {"--shard", "1/2"}), scratch.file("1.txt")), 0) << read_file(scratch.file("1.txt"));
  const nlohmann::json first = read_json(out + "/summary-shard-0-of-2.json");
  const nlohmann::json second = read_json(out + "/summary-shard-1-of-2.json");
  EXPECT_EQ(first["counts"]["sequences"], 1);
  EXPECT_EQ(second["counts"]["sequences"], 1);
  EXPECT_EQ(first["counts"]["horses"].get<int>() + second["counts"]["horses"].get<int>(), 2);
  // The unsharded run over the same folder then finds everything done and only writes the summary.
  ASSERT_EQ(run_varen_process(with(arguments, {"--resume"}), scratch.file("all.txt")), 0);
  const nlohmann::json all = read_json(out + "/summary.json");
  EXPECT_EQ(all["counts"]["frames_resumed"], 6);
  for (const std::string& item : item_dirs())
    EXPECT_EQ(read_file(out + "/" + item + "/params.json"), read_file(reference_out() + "/" + item + "/params.json")) << item;
}

TEST(BatchRegister, ACorruptAndAnEmptyFrameAreReportedAndTheRunGoesOn) {
  const testing::BatchFixture& fixture = batch_fixture();
  BatchScratch scratch("bad");
  const std::string dataset = scratch.file("dataset");
  batch_fs::copy(fixture.dataset, dataset, batch_fs::copy_options::recursive);
  const DatasetLayout layout = read_dataset_layout(dataset);
  const DatasetSequence& first = layout.horses[0].sequences[0];
  const DatasetSequence& second = layout.horses[1].sequences[0];
  write_file_atomically(first.frames[1].path, "ply\nformat binary_little_endian 1.0\nelement vertex 900\nproperty float x\nend_header\n\x01\x02");
  write_file_atomically(second.frames[0].path,
                        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  const std::string out = scratch.file("out");
  const std::vector<std::string> arguments = register_arguments(dataset, out);
  EXPECT_EQ(run_varen_process(arguments, scratch.file("log.txt")), 0) << read_file(scratch.file("log.txt"));
  const nlohmann::json summary = read_json(out + "/summary.json");
  EXPECT_EQ(summary["counts"]["frames_failed"], 2);
  EXPECT_EQ(summary["counts"]["frames_ok"], 4);
  ASSERT_EQ(summary["failures"].size(), 2u) << summary["failures"].dump();
  std::set<std::string> failed;
  for (const auto& failure : summary["failures"]) {
    failed.insert(failure["item"].get<std::string>());
    EXPECT_FALSE(failure["reason"].get<std::string>().empty());
  }
  EXPECT_EQ(failed, (std::set<std::string>{first.key() + "/" + first.frames[1].name, second.key() + "/" + second.frames[0].name}));
  const nlohmann::json empty = read_json(out + "/" + second.horse + "/sequences/" + second.name + "/" + second.frames[0].name + "/metrics.json");
  EXPECT_EQ(empty["status"], "failed");
  EXPECT_NE(empty["reason"].get<std::string>().find("no points"), std::string::npos) << empty["reason"];
  EXPECT_FALSE(batch_fs::exists(out + "/" + second.horse + "/sequences/" + second.name + "/" + second.frames[0].name + "/params.json"));
  // The frames after a bad one are tracked from the last good frame, and exported without the bad one.
  const std::map<std::string, NdArray> arrays = read_npz(out + "/" + first.horse + "/sequences/" + first.name + "/alignments.npz");
  std::vector<std::string> expected_export;
  for (const DatasetFrame* frame : {&first.frames[0], &first.frames[2]}) {
    const nlohmann::json metrics =
        read_json(out + "/" + first.horse + "/sequences/" + first.name + "/" + frame->name + "/metrics.json");
    EXPECT_EQ(metrics["status"], "ok");
    if (!metrics["refine"]["quality"]["missing_part"].get<bool>()) expected_export.push_back(frame->name);
  }
  EXPECT_EQ(arrays.at("frame_names").to_strings(), expected_export);
  const std::string csv = read_file(out + "/" + first.horse + "/sequences/" + first.name + "/summary.csv");
  EXPECT_NE(csv.find(first.frames[1].name + ",failed,"), std::string::npos) << csv;
  // --strict turns any failure into a non-zero exit; --resume recomputes only the failed frames.
  EXPECT_NE(run_varen_process(with(arguments, {"--strict", "--resume"}), scratch.file("strict.txt")), 0);
  EXPECT_EQ(read_json(out + "/summary.json")["counts"]["frames_resumed"], 4);
}

TEST(BatchRegister, ADatasetWhereNothingSucceedsExitsNonZero) {
  BatchScratch scratch("nothing");
  const std::string dataset = scratch.file("dataset");
  batch_fs::create_directories(dataset + "/h/prototype");
  write_file_atomically(dataset + "/h/prototype/scan.ply", "not a ply");
  batch_fs::create_directories(dataset + "/h/sequences/s");
  write_file_atomically(dataset + "/h/sequences/s/f0.ply", "not a ply");
  EXPECT_NE(run_varen_process(register_arguments(dataset, scratch.file("out")), scratch.file("log.txt")), 0);
  const nlohmann::json summary = read_json(scratch.file("out") + "/summary.json");
  EXPECT_EQ(summary["counts"]["prototypes_failed"], 1);
  EXPECT_EQ(summary["counts"]["frames_failed"], 1);
}

}  // namespace
}  // namespace varen::tools

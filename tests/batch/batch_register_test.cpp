// `varen register` end to end on the tiny simulated dataset of batch_fixture.h: accuracy against
// the simulator's ground truth (through `varen eval`), shards, kill-and-resume equality, bad
// frames. One reference run is shared; the tests that only need tracked frames start from its
// prototypes.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <set>
#include <sstream>
#include <thread>

#include "batch/batch_fixture.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/mesh_io.h"
#include "varen/model/io/npz.h"
#include "varen/model/io/params_io.h"
#include "varen/tools/batch/export_screening.h"
#include "varen/tools/batch/register_dataset.h"

namespace varen::tools {
namespace {

using testing::batch_fixture;
using testing::BatchScratch;
namespace batch_fs = std::filesystem;
using testing::run_varen_process;

const char* const kFrames[] = {"frame_000000", "frame_000001", "frame_000002"};

// The names of a metrics.json's flags.
std::vector<std::string> flag_names(const nlohmann::json& metrics) {
  std::vector<std::string> names;
  for (const nlohmann::json& flag : metrics["flags"]) names.push_back(flag["name"].get<std::string>());
  return names;
}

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
  return {"register",          dataset,     "--out", out,      "--model", fixture.model_path, "--config",
          fixture.config_path, "--threads", "2",     "--jobs", "2"};
}

std::vector<std::string> with(std::vector<std::string> arguments, const std::vector<std::string>& more) {
  arguments.insert(arguments.end(), more.begin(), more.end());
  return arguments;
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_file(path)); }

// The reference run, shared by every test that reads outputs: the two shards of the dataset into
// one folder (together the whole run, each item computed once), then the unsharded --resume that
// finds every item done and writes summary.json, then `varen eval` against the ground truth.
struct ReferenceRun {
  std::string out;
  nlohmann::json shards[2];
  nlohmann::json summary;
  std::string eval_log;
};

const ReferenceRun& reference_run() {
  static BatchScratch scratch("reference");
  static const ReferenceRun run = [] {
    const testing::BatchFixture& fixture = batch_fixture();
    ReferenceRun reference;
    reference.out = scratch.file("out");
    const std::vector<std::string> arguments = register_arguments(fixture.dataset, reference.out);
    for (int shard = 0; shard < 2; ++shard) {
      const std::string log = scratch.file("shard-" + std::to_string(shard) + ".txt");
      EXPECT_EQ(run_varen_process(with(arguments, {"--shard", std::to_string(shard) + "/2"}), log), 0)
          << read_file(log);
      reference.shards[shard] = read_json(reference.out + "/summary-shard-" + std::to_string(shard) + "-of-2.json");
    }
    const std::string log = scratch.file("all.txt");
    EXPECT_EQ(run_varen_process(with(arguments, {"--resume"}), log), 0) << read_file(log);
    reference.summary = read_json(reference.out + "/summary.json");
    reference.eval_log = scratch.file("eval.txt");
    EXPECT_EQ(run_varen_process({"eval", reference.out, "--ground-truth", fixture.dataset + "/ground-truth", "--model",
                                 fixture.model_path, "--threads", "2"},
                                reference.eval_log),
              0)
        << read_file(reference.eval_log);
    return reference;
  }();
  return run;
}

const std::string& reference_out() { return reference_run().out; }

// Copies item folders of the reference run into `out` ("<horse>/prototype",
// "<horse>/sequences/<seq>/<frame>"): a --resume run there starts with them done, so the tests
// about later frames do not pay for the prototype fits and the first frames again.
void seed_items(const std::string& out, const std::vector<std::string>& items) {
  for (const std::string& item : items) {
    batch_fs::create_directories(batch_fs::path(out + "/" + item).parent_path());
    batch_fs::copy(reference_out() + "/" + item, out + "/" + item, batch_fs::copy_options::recursive);
  }
}

// The prototypes and, when `first_frames`, frame_000000 of every sequence.
std::vector<std::string> seeded_items(bool first_frames) {
  std::vector<std::string> items;
  for (const DatasetHorse& horse : read_dataset_layout(batch_fixture().dataset).horses) {
    items.push_back(horse.name + "/prototype");
    if (first_frames)
      for (const DatasetSequence& sequence : horse.sequences)
        items.push_back(horse.name + "/sequences/" + sequence.name + "/" + kFrames[0]);
  }
  return items;
}

TEST(BatchRegister, TwoShardsIntoOneFolderDoTheWholeRunOnce) {
  const ReferenceRun& run = reference_run();
  for (const nlohmann::json& shard : run.shards) {
    EXPECT_EQ(shard["counts"]["sequences"], 1);
    EXPECT_EQ(shard["counts"]["horses"], 1);
    EXPECT_EQ(shard["counts"]["frames"], 3);
    EXPECT_EQ(shard["counts"]["frames_ok"], 3);
    EXPECT_EQ(shard["counts"]["frames_resumed"], 0);
    EXPECT_EQ(shard["counts"]["prototypes_ok"], 1);
  }
  // The unsharded run over the same folder then finds everything done and only writes the summary.
  EXPECT_EQ(run.summary["counts"]["frames_resumed"], 6);
  EXPECT_EQ(run.summary["counts"]["frames_ok"], 6);
  EXPECT_EQ(run.summary["counts"]["prototypes_ok"], 2);
}

TEST(BatchRegister, RegistersAndExportsEveryFrameNearTheGroundTruth) {
  const testing::BatchFixture& fixture = batch_fixture();
  const std::string& out = reference_out();
  const nlohmann::json& summary = reference_run().summary;
  EXPECT_EQ(summary["counts"]["frames"], 6);
  EXPECT_EQ(summary["counts"]["frames_ok"], 6);
  EXPECT_EQ(summary["counts"]["prototypes_ok"], 2);
  // Every scan shows the whole horse (coverage of the true meshes: head about 0.75, legs above
  // 0.8), so no frame is flagged missing_part. A frame is exported unless flagged far from its
  // scan: on these 1000-point capsule scans one frame (horse_001 neck-side 2) has a point 9.5 cm
  // from its refined mesh (scan_far_from_mesh) and 3.0 % of its points over 2 cm from the fit.
  EXPECT_GE(summary["counts"]["frames_exported"], 5);
  EXPECT_EQ(summary["counts"]["frames_exported"].get<int>() + summary["counts"]["frames_withheld"].get<int>(), 6);
  EXPECT_TRUE(summary["failures"].empty()) << summary["failures"].dump();
  EXPECT_EQ(summary["model"]["crc32"].get<std::string>().size(), 8u);
  bool noted_ground_truth = false;
  for (const auto& note : summary["notes"])
    noted_ground_truth |= note.get<std::string>().find("ground-truth") != std::string::npos;
  EXPECT_TRUE(noted_ground_truth);

  std::map<std::string, std::vector<std::string>> withheld;  // Per "<horse>/<seq>/<frame>".
  for (const DatasetHorse& horse : read_dataset_layout(fixture.dataset).horses) {
    const model::Params fitted = model::read_params(out + "/" + horse.name + "/prototype/params.json", fixture.model);
    for (const DatasetSequence& sequence : horse.sequences) {
      const std::string seq_out = out + "/" + horse.name + "/sequences/" + sequence.name;
      for (const char* frame : kFrames) {
        const model::Params tracked = model::read_params(seq_out + "/" + frame + "/params.json", fixture.model);
        // Tracking keeps the prototype's shape.
        EXPECT_EQ(tracked.betas, fitted.betas);
        const nlohmann::json metrics = read_json(seq_out + "/" + frame + "/metrics.json");
        EXPECT_EQ(metrics["status"], "ok");
        EXPECT_FALSE(metrics["refine"]["quality"]["missing_part"].get<bool>())
            << sequence.key() << "/" << frame << ": " << metrics["flags"].dump();
        // The scan the fit used is kept for the evaluation, at the run's scan size.
        EXPECT_EQ(cleaning::read_point_cloud(seq_out + "/" + frame + "/cleaned.ply", model::Units::Metres).size(),
                  1000);
        EXPECT_TRUE(metrics.contains("fit_reach")) << metrics.dump();
        withheld[sequence.key() + "/" + frame] = withhold_reasons(flag_names(metrics), ExportScreening{});
        // Every tracked frame is refined: the refined mesh is in the model's vertex order and
        // sits closer to the scan than the model fit it started from.
        EXPECT_EQ(model::read_mesh(seq_out + "/" + frame + "/refined.ply").num_vertices(),
                  fixture.model.num_vertices());
        EXPECT_LT(metrics["refine"]["scan_to_mesh_mm"]["mean"].get<double>(),
                  metrics["fit"]["scan_to_mesh_mm"]["mean"].get<double>());
      }
      // The export holds the frames without a withheld flag; summary.csv names the flags of the others.
      std::vector<std::string> exported;
      const std::string csv = read_file(seq_out + "/summary.csv");
      for (const char* frame : kFrames) {
        const std::vector<std::string>& reasons = withheld[sequence.key() + "/" + frame];
        if (reasons.empty()) exported.push_back(frame);
        std::string joined;
        for (const std::string& reason : reasons) joined += (joined.empty() ? "" : ";") + reason;
        EXPECT_NE(csv.find(std::string(frame) + ",ok,"), std::string::npos) << csv;
        EXPECT_NE(csv.find("," + joined + "\n", csv.find(frame)), std::string::npos) << frame << "\n" << csv;
      }
      const std::map<std::string, NdArray> arrays = read_npz(seq_out + "/alignments.npz");
      EXPECT_EQ(arrays.at("frame_names").to_strings(), exported);
      EXPECT_EQ(arrays.at("scan_points").shape,
                (std::vector<std::int64_t>{static_cast<std::int64_t>(exported.size()), 1000, 3}));
      EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
    }
  }

  // Accuracy against the simulator's truth through `varen eval`: mean vertex error over the
  // evaluation subset (mm). The scans hold 1000 points, about 5 cm apart on this horse, and the
  // near-cylindrical capsules let a limb twist about its own axis unseen, so the fit is good to
  // centimetres, not millimetres: measured with the shipped schedules, frames 7-15 mm and
  // prototypes 8 and 16 mm (the shape of horse_001, betas up to 2.4, is the hard part). A frame
  // in the wrong basin (left at the prototype's placement, flipped, a leg on the wrong side) is
  // 60 mm or more off. 25 mm per frame and 20 mm per sequence hold the measured values with a
  // margin for other platforms' floating point and stay far from those failures.
  const nlohmann::json evaluation = read_json(out + "/eval.json");
  ASSERT_EQ(evaluation["sequences"].size(), 2u) << read_file(reference_run().eval_log);
  for (const nlohmann::json& sequence : evaluation["sequences"]) {
    const nlohmann::json& s = sequence["summary"];
    EXPECT_EQ(s["vertex_error_frames"], 3);
    EXPECT_EQ(s["refined_frames"], 3);
    EXPECT_LT(s["refined_vertex_error_mean_mm"].get<double>(), 20.0) << sequence["sequence"];
    for (const nlohmann::json& frame : sequence["frames"]) {
      EXPECT_LT(frame["truth_errors"]["refined_mm"]["mean"].get<double>(), 25.0)
          << sequence["sequence"] << "/" << frame["frame"];
      EXPECT_GT(frame["truth_errors"]["with_data"]["vertices"].get<int>(), 0);
    }
  }
  for (const nlohmann::json& prototype : evaluation["prototypes"]["frames"])
    EXPECT_LT(prototype["vertex_error_mm"]["mean"].get<double>(), 25.0) << prototype["horse"];
  // Refinement moves the surface onto the scan where it has data, and the truth is there: on those
  // vertices the refined mesh is nearer the truth than the model fit (measured: 0.4-0.8 mm per frame).
  const nlohmann::json& run = evaluation["run"];
  EXPECT_LT(run["refined_with_data_mean_mm"].get<double>(), run["model_with_data_mean_mm"].get<double>());
}

// Waits until `count` tracked frames of the run in `out` are complete, then SIGKILLs it.
void kill_after_frames(pid_t pid, const std::string& out, int count) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    int done = 0;
    if (batch_fs::exists(out))
      for (const auto& entry : batch_fs::recursive_directory_iterator(out))
        done += entry.path().filename() == "metrics.json" &&
                entry.path().parent_path().filename().string().rfind("frame_", 0) == 0;
    if (done >= count) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
}

// The run starts with the reference's prototypes and first frames (seed_items) and is killed
// while tracking the next ones, which is where a long run spends its time.
TEST(BatchRegister, AKilledRunResumedGivesTheSameBytes) {
  BatchScratch scratch("kill");
  const std::string out = scratch.file("out");
  seed_items(out, seeded_items(true));
  const std::vector<std::string> arguments = with(register_arguments(batch_fixture().dataset, out), {"--resume"});
  const int killed =
      run_varen_process(arguments, scratch.file("killed.txt"), [&](pid_t pid) { kill_after_frames(pid, out, 3); });
  ASSERT_EQ(killed, -SIGKILL) << "the run ended before it could be killed: " << read_file(scratch.file("killed.txt"));
  EXPECT_FALSE(batch_fs::exists(out + "/summary.json"));
  ASSERT_EQ(run_varen_process(arguments, scratch.file("resumed.txt")), 0) << read_file(scratch.file("resumed.txt"));

  const nlohmann::json summary = read_json(out + "/summary.json");
  EXPECT_GE(summary["counts"]["frames_resumed"].get<int>(), 3);
  EXPECT_LT(summary["counts"]["frames_resumed"].get<int>(), 6);
  EXPECT_EQ(summary["counts"]["frames_ok"], 6);
  for (const std::string& item : item_dirs()) {
    for (const char* file : {"params.json", "scan.ply", "refined.ply"}) {
      const std::string path = out + "/" + item + "/" + file;
      if (item.find("/prototype") != std::string::npos && std::string(file) == "refined.ply") continue;
      EXPECT_EQ(read_file(path), read_file(reference_out() + "/" + item + "/" + file)) << path;
    }
  }
  for (const auto& entry : batch_fs::recursive_directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST(BatchRegister, ACorruptAndAnEmptyFrameAreReportedAndTheRunGoesOn) {
  const testing::BatchFixture& fixture = batch_fixture();
  BatchScratch scratch("bad");
  const std::string dataset = scratch.file("dataset");
  batch_fs::copy(fixture.dataset, dataset, batch_fs::copy_options::recursive);
  const DatasetLayout layout = read_dataset_layout(dataset);
  const DatasetSequence& first = layout.horses[0].sequences[0];
  const DatasetSequence& second = layout.horses[1].sequences[0];
  write_file_atomically(
      first.frames[1].path,
      "ply\nformat binary_little_endian 1.0\nelement vertex 900\nproperty float x\nend_header\n\x01\x02");
  write_file_atomically(
      second.frames[0].path,
      "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  const std::string out = scratch.file("out");
  // The first sequence's first frame is good: it comes from the reference with the prototypes.
  std::vector<std::string> seeded = seeded_items(false);
  seeded.push_back(first.horse + "/sequences/" + first.name + "/" + first.frames[0].name);
  seed_items(out, seeded);
  // --export-flagged: the export then holds every ok frame, whatever its flags.
  const std::vector<std::string> arguments = with(register_arguments(dataset, out), {"--resume", "--export-flagged"});
  EXPECT_EQ(run_varen_process(arguments, scratch.file("log.txt")), 0) << read_file(scratch.file("log.txt"));
  const nlohmann::json summary = read_json(out + "/summary.json");
  EXPECT_EQ(summary["counts"]["frames_withheld"], 0);
  EXPECT_EQ(summary["counts"]["frames_failed"], 2);
  EXPECT_EQ(summary["counts"]["frames_ok"], 4);
  EXPECT_EQ(summary["counts"]["frames_resumed"], 1);
  ASSERT_EQ(summary["failures"].size(), 2u) << summary["failures"].dump();
  std::set<std::string> failed;
  for (const auto& failure : summary["failures"]) {
    failed.insert(failure["item"].get<std::string>());
    EXPECT_FALSE(failure["reason"].get<std::string>().empty());
  }
  EXPECT_EQ(failed, (std::set<std::string>{first.key() + "/" + first.frames[1].name,
                                           second.key() + "/" + second.frames[0].name}));
  const nlohmann::json empty =
      read_json(out + "/" + second.horse + "/sequences/" + second.name + "/" + second.frames[0].name + "/metrics.json");
  EXPECT_EQ(empty["status"], "failed");
  EXPECT_NE(empty["reason"].get<std::string>().find("no points"), std::string::npos) << empty["reason"];
  EXPECT_FALSE(batch_fs::exists(out + "/" + second.horse + "/sequences/" + second.name + "/" + second.frames[0].name +
                                "/params.json"));
  // The frame after a bad one is tracked from the last good frame (the first sequence) or placed
  // rigidly (the second); the export holds exactly the registered frames.
  EXPECT_EQ(
      read_npz(out + "/" + first.horse + "/sequences/" + first.name + "/alignments.npz").at("frame_names").to_strings(),
      (std::vector<std::string>{first.frames[0].name, first.frames[2].name}));
  EXPECT_EQ(read_npz(out + "/" + second.horse + "/sequences/" + second.name + "/alignments.npz")
                .at("frame_names")
                .to_strings(),
            (std::vector<std::string>{second.frames[1].name, second.frames[2].name}));
  const std::string csv = read_file(out + "/" + first.horse + "/sequences/" + first.name + "/summary.csv");
  EXPECT_NE(csv.find(first.frames[1].name + ",failed,"), std::string::npos) << csv;
  // --strict turns any failure into a non-zero exit; --resume recomputes only the failed frames.
  EXPECT_NE(run_varen_process(with(arguments, {"--strict"}), scratch.file("strict.txt")), 0);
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

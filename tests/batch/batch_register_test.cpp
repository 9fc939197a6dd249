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
#include "batch/reference_run.h"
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
using testing::item_dirs;
using testing::kFrames;
using testing::moved_dataset_copy;
using testing::read_json;
using testing::reference_out;
using testing::reference_run;
using testing::ReferenceRun;
using testing::register_arguments;
using testing::run_varen_process;
using testing::seed_items;
using testing::seeded_items;
using testing::with;

// The names of a metrics.json's flags.
std::vector<std::string> flag_names(const nlohmann::json& metrics) {
  std::vector<std::string> names;
  for (const nlohmann::json& flag : metrics["flags"]) names.push_back(flag["name"].get<std::string>());
  return names;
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
  EXPECT_EQ(run.summary["recomputed"], nlohmann::json::array());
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
  BatchScratch scratch("bad");
  // Placed as the reference's dataset and out are, so the seeded items keep their dataset path.
  const auto [dataset, out] = moved_dataset_copy(scratch);
  const DatasetLayout layout = read_dataset_layout(dataset);
  const DatasetSequence& first = layout.horses[0].sequences[0];
  const DatasetSequence& second = layout.horses[1].sequences[0];
  write_file_atomically(
      first.frames[1].path,
      "ply\nformat binary_little_endian 1.0\nelement vertex 900\nproperty float x\nend_header\n\x01\x02");
  write_file_atomically(
      second.frames[0].path,
      "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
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

// Sharded runs and concurrent runs on one output folder, through the `varen` CLI on the batch
// fixture: the shard summaries merged into the whole run's, two shards at once sharing a
// prototype that only one of them fits, and a second run refused while a first holds the folder.

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <set>
#include <thread>

#include "batch/batch_fixture.h"
#include "batch/reference_run.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/tools/batch/dataset_layout.h"
#include "varen/tools/batch/output_lock.h"
#include "varen/tools/batch/run_lock.h"
#include "varen/tools/batch/shard_merge.h"

namespace varen::tools {
namespace {

using testing::batch_fixture;
using testing::BatchScratch;
using testing::read_json;
using testing::reference_out;
using testing::reference_run;
using testing::register_arguments;
using testing::run_varen_process;
using testing::seed_items;
using testing::seeded_items;
using testing::with;
namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

TEST(BatchShards, TheMergedSummaryCountsTheWholeRun) {
  const testing::ReferenceRun& run = reference_run();
  const nlohmann::json merged = merge_shard_summaries(run.out, 2, {"varen", "merge-shards"});
  nlohmann::json counts = merged["counts"], whole = run.summary["counts"];
  // The whole run read every frame back from the shards; the shards computed them.
  EXPECT_EQ(counts["frames_resumed"], 0);
  counts.erase("frames_resumed");
  whole.erase("frames_resumed");
  EXPECT_EQ(counts, whole);
  EXPECT_EQ(merged["prototypes"], (nlohmann::json{{"horse_000", "fitted"}, {"horse_001", "fitted"}}));
  EXPECT_EQ(merged["shard"], (nlohmann::json{{"index", 0}, {"count", 1}}));
  ASSERT_EQ(merged["merged_shards"].size(), 2u);
  EXPECT_EQ(merged["merged_shards"][1]["summary"], "summary-shard-1-of-2.json");
  EXPECT_EQ(merged["failures"], nlohmann::json::array());
  EXPECT_EQ(merged["model"], run.summary["model"]);
  EXPECT_EQ(merged["configs"], run.summary["configs"]);
  // The whole run's process read the model and every item's outputs: tens of MiB at least.
  EXPECT_GT(run.summary["timings"]["peak_memory_mb"].get<double>(), 20.0);
  EXPECT_LT(run.summary["timings"]["peak_memory_mb"].get<double>(), 24576.0);
  EXPECT_DOUBLE_EQ(merged["timings"]["peak_memory_mb"].get<double>(),
                   std::max(run.shards[0]["timings"]["peak_memory_mb"].get<double>(),
                            run.shards[1]["timings"]["peak_memory_mb"].get<double>()));
  EXPECT_DOUBLE_EQ(merged["timings"]["total_seconds"].get<double>(),
                   run.shards[0]["timings"]["total_seconds"].get<double>() +
                       run.shards[1]["timings"]["total_seconds"].get<double>());
}

TEST(BatchShards, AMissingOrForeignShardSummaryIsRefusedByName) {
  BatchScratch scratch("merge-bad");
  const std::string out = scratch.file("out");
  fs::create_directories(out);
  for (const char* name : {"summary-shard-0-of-2.json", "summary-shard-1-of-2.json"})
    fs::copy_file(reference_out() + "/" + name, out + "/" + name);
  const std::string shard1 = out + "/summary-shard-1-of-2.json";

  fs::remove(shard1);
  std::string message = error_of([&] { merge_shard_summaries(out, 2, {}); });
  EXPECT_NE(message.find("1 of 2 shards have no summary (shard 1)"), std::string::npos) << message;
  EXPECT_NE(message.find("--resume"), std::string::npos) << message;
  const std::string log = scratch.file("merge.txt");
  EXPECT_EQ(run_varen_process({"merge-shards", out, "--shards", "2"}, log), 1) << read_file(log);
  EXPECT_NE(read_file(log).find("(shard 1)"), std::string::npos) << read_file(log);
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
  EXPECT_EQ(run_varen_process({"merge-shards", out, "--shards", "1"}, log), 2) << read_file(log);

  nlohmann::json foreign = reference_run().shards[1];
  foreign["model"]["crc32"] = "00000000";
  write_file_atomically(shard1, foreign.dump());
  message = error_of([&] { merge_shard_summaries(out, 2, {}); });
  EXPECT_NE(message.find("summary-shard-1-of-2.json: key 'model': differs from summary-shard-0-of-2.json"),
            std::string::npos)
      << message;

  EXPECT_EQ(run_varen_process({"merge-shards", reference_out(), "--shards", "2"}, log), 0) << read_file(log);
  EXPECT_NE(read_file(log).find("merged 2 shards: 6 of 6 frames registered"), std::string::npos) << read_file(log);
}

TEST(BatchShards, AShardWithNothingToDoSucceeds) {
  // Three shards of two sequences: the third has no sequence and no horse of its own.
  BatchScratch scratch("empty-shard");
  const std::string out = scratch.file("out"), log = scratch.file("log.txt");
  EXPECT_EQ(run_varen_process(with(register_arguments(batch_fixture().dataset, out), {"--shard", "2/3"}), log), 0)
      << read_file(log);
  const nlohmann::json summary = read_json(out + "/summary-shard-2-of-3.json");
  EXPECT_EQ(summary["counts"]["frames"], 0);
  EXPECT_EQ(summary["counts"]["horses"], 0);
  EXPECT_EQ(summary["prototypes"], nlohmann::json::object());
}

TEST(BatchShards, TwoShardsAtOnceFitTheirSharedPrototypeOnce) {
  // One horse with its sequence twice: each shard tracks one copy and needs the prototype.
  BatchScratch scratch("shared-prototype");
  const DatasetLayout layout = read_dataset_layout(batch_fixture().dataset);
  const DatasetHorse& horse = layout.horses.at(0);
  const std::string sequence = horse.sequences.at(0).name;
  const std::string dataset = scratch.file("dataset"), out = scratch.file("out");
  fs::create_directories(dataset);
  fs::copy(batch_fixture().dataset + "/" + horse.name, dataset + "/" + horse.name, fs::copy_options::recursive);
  fs::copy(dataset + "/" + horse.name + "/sequences/" + sequence,
           dataset + "/" + horse.name + "/sequences/" + sequence + "-again", fs::copy_options::recursive);

  int status[2] = {-1, -1};
  std::thread shards[2];
  for (int shard = 0; shard < 2; ++shard)
    shards[shard] = std::thread([&, shard] {
      status[shard] = run_varen_process(
          with(register_arguments(dataset, out), {"--shard", std::to_string(shard) + "/2"}),
          scratch.file("shard-" + std::to_string(shard) + ".txt"));
    });
  for (std::thread& thread : shards) thread.join();
  for (int shard = 0; shard < 2; ++shard)
    ASSERT_EQ(status[shard], 0) << read_file(scratch.file("shard-" + std::to_string(shard) + ".txt"));

  std::multiset<std::string> statuses;
  for (int shard = 0; shard < 2; ++shard)
    statuses.insert(read_json(out + "/summary-shard-" + std::to_string(shard) + "-of-2.json")["prototypes"][horse.name]
                        .get<std::string>());
  EXPECT_EQ(statuses, (std::multiset<std::string>{"fitted", "reused"}));
  // Both copies are tracked from the same prototype exactly as the reference run tracked the original.
  for (const std::string& copy : {sequence, sequence + "-again"})
    for (const char* frame : testing::kFrames) {
      const std::string item = horse.name + "/sequences/" + copy + "/" + frame + "/params.json";
      const std::string original = horse.name + "/sequences/" + sequence + "/" + frame + "/params.json";
      EXPECT_EQ(read_file(out + "/" + item), read_file(reference_out() + "/" + original)) << item;
    }
  EXPECT_EQ(read_file(out + "/" + horse.name + "/prototype/params.json"),
            read_file(reference_out() + "/" + horse.name + "/prototype/params.json"));
  for (const auto& entry : fs::recursive_directory_iterator(out))
    EXPECT_NE(entry.path().extension(), ".lock") << entry.path();
}

TEST(BatchShards, ASecondRunOnAFolderInUseIsRefusedAndWritesNothing) {
  BatchScratch scratch("in-use");
  const std::string dataset = batch_fixture().dataset;

  // A folder held by a live process (this test) is refused before anything is written.
  const std::string held = scratch.file("held");
  const LockAttempt lock = try_take_lock(run_lock_path(held, Shard{0, 1}), this_process("the test's run"));
  ASSERT_TRUE(lock.lock);
  const std::string log = scratch.file("refused.txt");
  EXPECT_EQ(run_varen_process(register_arguments(dataset, held), log), 1) << read_file(log);
  const std::string message = read_file(log);
  EXPECT_NE(message.find("in use by pid " + std::to_string(::getpid())), std::string::npos) << message;
  EXPECT_NE(message.find("register.lock"), std::string::npos) << message;
  EXPECT_EQ(std::distance(fs::directory_iterator(held), {}), 1) << "only the lock is there";

  // Two real runs on one folder: the one that starts while the other works is refused.
  const std::string out = scratch.file("out");
  seed_items(out, seeded_items(false));
  int first = -1, second = -1;
  std::string second_log = scratch.file("second.txt");
  first = run_varen_process(with(register_arguments(dataset, out), {"--resume"}), scratch.file("first.txt"),
                            [&](pid_t) {
                              while (!fs::exists(run_lock_path(out, Shard{0, 1})))
                                std::this_thread::sleep_for(std::chrono::milliseconds(5));
                              second = run_varen_process(with(register_arguments(dataset, out), {"--resume"}),
                                                         second_log);
                            });
  EXPECT_EQ(first, 0) << read_file(scratch.file("first.txt"));
  EXPECT_EQ(second, 1) << read_file(second_log);
  EXPECT_NE(read_file(second_log).find("in use by pid"), std::string::npos) << read_file(second_log);
  EXPECT_EQ(read_json(out + "/summary.json")["counts"]["frames_ok"], 6);
}

}  // namespace
}  // namespace varen::tools

// `varen merge-shards OUT --shards N`: the summary.json of a run done as N shards
// (tools/batch/shard_merge.h), under the output folder's run lock, so it refuses while a shard
// still runs.

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "varen/model/io/atomic_file.h"
#include "varen/tools/batch/dataset_shard.h"
#include "varen/tools/batch/run_lock.h"
#include "varen/tools/batch/shard_merge.h"

namespace varen::cli {
namespace {

struct MergeShardsFlags {
  std::string out;
  int shards = 0;
};

}  // namespace

void add_merge_shards_command(CLI::App& app) {
  auto flags = std::make_shared<MergeShardsFlags>();
  CLI::App* command = app.add_subcommand(
      "merge-shards",
      "Merge the shard summaries of a `varen register --shard i/N` run into OUT/summary.json (after every "
      "shard finished; the sequences' own outputs are complete already)");
  command->add_option("out", flags->out, "Output folder the shards wrote")->required()->check(CLI::ExistingDirectory);
  command->add_option("--shards", flags->shards, "N, the shard count of the run")
      ->required()
      ->check(whole_number(2));
  command->callback([flags] {
    const std::unique_ptr<tools::OutputLock> lock =
        tools::lock_output_folder(flags->out, tools::Shard{0, 1}, "varen merge-shards",
                                  [](const std::string& note) { std::cerr << "note: " << note << "\n"; });
    const nlohmann::json merged = tools::merge_shard_summaries(flags->out, flags->shards, own_command_line());
    const std::string path = (std::filesystem::path(flags->out) / "summary.json").string();
    write_file_atomically(path, merged.dump(2) + "\n");
    const nlohmann::json& counts = merged.at("counts");
    std::cout << "merged " << flags->shards << " shards: " << counts.at("frames_ok") << " of " << counts.at("frames")
              << " frames registered, " << counts.at("frames_failed") << " failed, " << counts.at("frames_exported")
              << " exported, " << counts.at("prototypes_failed") << " prototypes failed; " << path << "\n";
  });
}

}  // namespace varen::cli

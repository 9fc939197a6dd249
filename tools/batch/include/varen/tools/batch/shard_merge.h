#pragma once
// The summary of a sharded run: the N shard summaries of one run (register_dataset.h,
// OUT/summary-shard-<i>-of-<N>.json) merged into the run's summary.json. Every sequence belongs to
// one shard, whose run wrote its summary.csv and alignments.npz, so the summaries are all that
// is left to merge.
//
// The merged document has the keys of a whole-dataset run's summary.json: `shard` {0, 1}; counts
// summed over the shards, except the horses and prototypes, counted once per horse (a prototype
// several shards needed is fitted by one and reused by the others); `prototypes` "fitted" when a
// shard fitted it, else "reused" when one read it back, else "failed"; `failures` and `recomputed`
// of every shard, each item once; `started` the earliest, `finished` the latest; `timings` the
// sums of the shards' own (machine time, not the run's wall time) but `peak_memory_mb`, the
// largest shard's; and `merged_shards`, one entry
// per shard: {index, summary, command_line, started, finished, resume, total_seconds, counts}.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace varen::tools {

// Reads the `count` shard summaries of `out_dir` and merges them. Throws varen::Error naming
// every missing shard, or the shard file and key that disagree with shard 0 (a summary of another
// run: dataset, model, configs, units, threads per job, export settings, varen version).
nlohmann::json merge_shard_summaries(const std::string& out_dir, int count,
                                     const std::vector<std::string>& command_line);

}  // namespace varen::tools

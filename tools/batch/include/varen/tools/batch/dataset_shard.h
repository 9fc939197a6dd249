#pragma once
// A deterministic split of a dataset's sequences into N shards, for cluster job arrays: shard i
// of N (0 <= i < N) takes the sequences whose position in the list of all sequences, sorted by
// "<horse>/<sequence>", is congruent to i modulo N. Every sequence lands in exactly one shard, the
// shards differ in size by at most one sequence, and the split depends only on the names.

#include <string>
#include <vector>

#include "varen/tools/batch/dataset_layout.h"

namespace varen::tools {

struct Shard {
  int index = 0;  // 0-based: Slurm's $SLURM_ARRAY_TASK_ID with --array=0-(N-1).
  int count = 1;
};

// Parses "i/N". Throws varen::Error naming `field`, the flag or key the text came from (e.g.
// "--shard"), unless 0 <= i < N.
Shard parse_shard(const std::string& text, const std::string& field = "shard");

// The sequences of `shard`, in key order; pointers into `layout`.
std::vector<const DatasetSequence*> shard_sequences(const DatasetLayout& layout, const Shard& shard);

}  // namespace varen::tools

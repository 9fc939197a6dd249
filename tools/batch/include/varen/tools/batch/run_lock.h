#pragma once
// The locks of a `varen register` run in its output folder (output_lock.h), so that two runs never
// write the same items:
//   OUT/register.lock                    a whole-dataset run (and `varen merge-shards`);
//   OUT/register-shard-<i>-of-<N>.lock   shard i of N;
//   OUT/<horse>/prototype.lock           while a run fits or reads back that horse's prototype.
// Shards of one N do not conflict: their sequences are disjoint and the prototypes they share
// are fitted by one of them while the others wait. Every other pair of run locks conflicts.

#include <functional>
#include <memory>
#include <string>

#include "varen/tools/batch/dataset_shard.h"
#include "varen/tools/batch/output_lock.h"

namespace varen::tools {

std::string run_lock_path(const std::string& out_dir, const Shard& shard);
std::string prototype_lock_path(const std::string& out_dir, const std::string& horse);

// Takes the run lock of `shard` in `out_dir` for `purpose` (e.g. "varen register, shard 1 of 4").
// Stale locks (output_lock.h) are broken, each reported through `note`. Throws varen::Error
// naming the lock file and its holder when a live run holds it or a conflicting lock.
std::unique_ptr<OutputLock> lock_output_folder(const std::string& out_dir, const Shard& shard,
                                               const std::string& purpose,
                                               const std::function<void(const std::string&)>& note,
                                               const LockOptions& options = {});

}  // namespace varen::tools

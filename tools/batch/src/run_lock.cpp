#include "varen/tools/batch/run_lock.h"

#include <filesystem>
#include <optional>
#include <regex>

#include "varen/model/error.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

// The shard a run lock's file name stands for; std::nullopt for other files.
std::optional<Shard> shard_of_lock(const std::string& name) {
  if (name == "register.lock") return Shard{0, 1};
  static const std::regex pattern(R"(register-shard-(\d+)-of-(\d+)\.lock)");
  std::smatch match;
  if (!std::regex_match(name, match, pattern)) return std::nullopt;
  return Shard{std::stoi(match[1]), std::stoi(match[2])};
}

bool conflicts(const Shard& a, const Shard& b) { return a.count <= 1 || b.count <= 1 || a.count != b.count; }

Error in_use(const std::string& out_dir, const std::string& lock, const LockHolder& holder) {
  return file_error(out_dir, "in use by " + holder.describe() + " (lock " + lock +
                                 "); if that run is gone, delete the lock file");
}

}  // namespace

std::string run_lock_path(const std::string& out_dir, const Shard& shard) {
  if (shard.count <= 1) return (fs::path(out_dir) / "register.lock").string();
  return (fs::path(out_dir) /
          ("register-shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".lock"))
      .string();
}

std::string prototype_lock_path(const std::string& out_dir, const std::string& horse) {
  return (fs::path(out_dir) / horse / "prototype.lock").string();
}

std::unique_ptr<OutputLock> lock_output_folder(const std::string& out_dir, const Shard& shard,
                                               const std::string& purpose,
                                               const std::function<void(const std::string&)>& note,
                                               const LockOptions& options) {
  const LockHolder self = this_process(purpose);
  const std::string own_path = run_lock_path(out_dir, shard);
  LockAttempt attempt = try_take_lock(own_path, self, options);
  if (!attempt.lock) throw in_use(out_dir, own_path, attempt.holder);
  if (!attempt.broken.empty()) note("broke the stale lock " + own_path + " of " + attempt.broken);
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(out_dir, error)) {
    const std::string name = entry.path().filename().string();
    const std::optional<Shard> other = shard_of_lock(name);
    if (!other || entry.path() == fs::path(own_path) || !conflicts(shard, *other)) continue;
    const std::optional<HeldLock> held = read_lock(entry.path().string());
    if (!held) continue;
    const std::string gone = holder_gone(held->holder, self, held->heartbeat_age, options);
    if (gone.empty()) throw in_use(out_dir, entry.path().string(), held->holder);
    if (break_lock(entry.path().string(), held->holder))
      note("broke the stale lock " + entry.path().string() + " of " + held->holder.describe() + ": " + gone);
  }
  if (error) throw file_error(out_dir, "cannot list the output folder: " + error.message());
  return std::move(attempt.lock);
}

}  // namespace varen::tools

#pragma once
// Lock files in a shared output folder, safe on a network file system (no flock, no fcntl locks):
// a lock is taken by writing its holder to a private temporary file and hard-linking that file to
// the lock's name, which succeeds for exactly one process on every POSIX file system, NFS included;
// the lock's content is complete when the name appears. A stale lock is broken by renaming it
// aside, which again only one process can do.
//
// A holder refreshes its lock's modification time every `heartbeat_seconds`. A lock is stale when
// its holder is known to be gone: a process on this host that has ended, a Slurm task whose
// current run is this process (Slurm runs one instance of a task: a requeued task finds its
// killed run's locks), or a heartbeat older than `stale_after_seconds` (a holder on another host
// that died with its machine).

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace varen::tools {

// Who holds a lock: what a lock file contains (JSON, the field names below).
struct LockHolder {
  std::string host;           // gethostname().
  long pid = 0;
  std::string process_start;  // /proc/<pid>/stat's start time in clock ticks: tells a reused pid apart.
  std::string slurm_task;     // "<array job>_<task>" in a Slurm array, "<job>" in a plain job, else "".
  int slurm_restart = 0;      // $SLURM_RESTART_COUNT: how often Slurm requeued the task.
  std::string purpose;        // What the holder does, for messages ("varen register, shard 1 of 4").
  std::string started;        // UTC, ISO 8601.

  nlohmann::json to_json() const;
  // Throws varen::Error naming `source` when a field is missing or of the wrong type.
  static LockHolder from_json(const nlohmann::json& json, const std::string& source);
  // "pid 123 on host node7 (Slurm task 45_2), since 2026-01-01T00:00:00Z: varen register".
  std::string describe() const;
};

// The calling process as a lock holder.
LockHolder this_process(const std::string& purpose);

struct LockOptions {
  double heartbeat_seconds = 30.0;     // How often a holder refreshes its lock's modification time.
  double stale_after_seconds = 300.0;  // A lock whose heartbeat is older than this is stale.
  double poll_seconds = 0.5;           // How often wait_for_lock looks again.
};

// Why the holder of a lock is known to be gone, or "" when it may be alive. `heartbeat_age` is
// the lock file's age in seconds by this host's clock.
std::string holder_gone(const LockHolder& holder, const LockHolder& self, double heartbeat_age,
                        const LockOptions& options);

struct LockAttempt;

// A held lock: refreshed by a background thread, removed when destroyed (unless another process
// broke it as stale meanwhile).
class OutputLock {
 public:
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock();
  const std::string& path() const;

 private:
  struct State;
  explicit OutputLock(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
  friend LockAttempt try_take_lock(const std::string&, const LockHolder&, const LockOptions&);
};

struct LockAttempt {
  std::unique_ptr<OutputLock> lock;  // Set when taken.
  LockHolder holder;                 // When not taken: who holds it.
  std::string broken;                // When taken over from a stale holder: why it was stale.
};

// Takes the lock at `path` when it is free or its holder is gone (holder_gone); otherwise returns
// who holds it. Creates the lock's folder. Throws varen::Error naming the path when the folder
// cannot be written.
LockAttempt try_take_lock(const std::string& path, const LockHolder& self, const LockOptions& options = {});

// Waits until the lock at `path` can be taken, trying every `poll_seconds`; calls `on_wait` once,
// with the holder, when it has to wait. Throws as try_take_lock.
struct WaitedLock {
  std::unique_ptr<OutputLock> lock;
  bool waited = false;  // Another holder had it first.
  std::string broken;   // As LockAttempt::broken.
};
WaitedLock wait_for_lock(const std::string& path, const LockHolder& self, const LockOptions& options,
                         const std::function<void(const LockHolder&)>& on_wait);

// A lock file as found: its holder and its heartbeat's age in seconds by this host's clock.
struct HeldLock {
  LockHolder holder;
  double heartbeat_age = 0.0;
};
// std::nullopt when there is no lock at `path` (or it vanished while being read). Throws
// varen::Error naming the path when it exists but is not a lock file.
std::optional<HeldLock> read_lock(const std::string& path);

// Removes the lock at `path` if its holder is still `holder` (a stale lock found by a scan of the
// folder); true when it was removed.
bool break_lock(const std::string& path, const LockHolder& holder);

}  // namespace varen::tools

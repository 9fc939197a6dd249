// The lock files of a shared output folder (output_lock.h, run_lock.h): one holder at a time,
// stale locks of ended processes, requeued Slurm tasks and stopped heartbeats broken, live ones
// never, and the run locks' conflicts between whole runs and shards.

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "batch/batch_fixture.h"
#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/tools/batch/output_lock.h"
#include "varen/tools/batch/run_lock.h"

namespace varen::tools {
namespace {

using testing::BatchScratch;

// A holder on this host that is another live process: our parent (the test runner).
LockHolder live_other_process() {
  LockHolder other = this_process("another run");
  other.pid = static_cast<long>(::getppid());
  other.process_start.clear();
  return other;
}

// A holder on this host whose process has ended: a child that exited and was reaped.
LockHolder ended_process() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  LockHolder ended = this_process("an ended run");
  ended.pid = static_cast<long>(child);
  ended.process_start = "1";
  return ended;
}

LockHolder on_another_host(const std::string& slurm_task = "", int restart = 0) {
  LockHolder holder = this_process("a run elsewhere");
  holder.host = "node-that-is-not-this-one";
  holder.pid = 4242;
  holder.process_start = "99";
  holder.slurm_task = slurm_task;
  holder.slurm_restart = restart;
  return holder;
}

void write_lock(const std::string& path, const LockHolder& holder) {
  write_file_atomically(path, holder.to_json().dump() + "\n");
}

void age_file(const std::string& path, double seconds) {
  const std::filesystem::file_time_type now = std::filesystem::file_time_type::clock::now();
  std::filesystem::last_write_time(
      path, now - std::chrono::duration_cast<std::filesystem::file_time_type::duration>(
                      std::chrono::duration<double>(seconds)));
}

TEST(OutputLock, OneHolderAtATimeAndTheFileGoesWithTheLock) {
  BatchScratch scratch("lock-one");
  const std::string path = scratch.file("sub/a.lock");
  const LockHolder self = this_process("the test");
  LockAttempt first = try_take_lock(path, self);
  ASSERT_TRUE(first.lock);
  EXPECT_TRUE(first.broken.empty());
  const std::optional<HeldLock> held = read_lock(path);
  ASSERT_TRUE(held);
  EXPECT_EQ(held->holder.to_json(), self.to_json());
  EXPECT_LT(held->heartbeat_age, 5.0);

  // Another live process is refused and told who holds it.
  const LockAttempt second = try_take_lock(path, live_other_process());
  EXPECT_FALSE(second.lock);
  EXPECT_EQ(second.holder.pid, self.pid);
  EXPECT_NE(second.holder.describe().find("pid " + std::to_string(self.pid)), std::string::npos);

  first.lock.reset();
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(try_take_lock(path, live_other_process()).lock);
  // No temporary files are left next to the lock.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(scratch.file("sub")), {}), 0);
}

TEST(OutputLock, TheLockOfAnEndedProcessOnThisHostIsBroken) {
  BatchScratch scratch("lock-ended");
  const std::string path = scratch.file("a.lock");
  write_lock(path, ended_process());
  const LockAttempt attempt = try_take_lock(path, this_process("the test"));
  ASSERT_TRUE(attempt.lock);
  EXPECT_NE(attempt.broken.find("has ended"), std::string::npos) << attempt.broken;
  EXPECT_EQ(read_lock(path)->holder.pid, static_cast<long>(::getpid()));
}

TEST(OutputLock, ARequeuedSlurmTaskBreaksTheLockOfItsKilledRunOnly) {
  BatchScratch scratch("lock-slurm");
  const std::string path = scratch.file("a.lock");
  LockHolder requeued = this_process("the requeued task");
  requeued.slurm_task = "45_2";
  requeued.slurm_restart = 1;
  write_lock(path, on_another_host("45_2", 0));
  const LockAttempt taken = try_take_lock(path, requeued);
  ASSERT_TRUE(taken.lock);
  EXPECT_NE(taken.broken.find("requeued"), std::string::npos) << taken.broken;

  // Two processes of one run of one task (two steps of one job) are both alive.
  const std::string other_path = scratch.file("b.lock");
  write_lock(other_path, on_another_host("45_2", 1));
  EXPECT_FALSE(try_take_lock(other_path, requeued).lock);
  // Another task's lock elsewhere is alive while its heartbeat is.
  write_lock(other_path, on_another_host("45_3", 0));
  EXPECT_FALSE(try_take_lock(other_path, requeued).lock);
}

TEST(OutputLock, ALockWithoutHeartbeatIsStaleAndAHolderKeepsItsOwnFresh) {
  BatchScratch scratch("lock-heartbeat");
  const std::string path = scratch.file("a.lock");
  LockOptions options;
  options.stale_after_seconds = 60.0;
  write_lock(path, on_another_host());
  age_file(path, 30.0);
  EXPECT_FALSE(try_take_lock(path, this_process("the test"), options).lock);
  age_file(path, 90.0);
  const LockAttempt taken = try_take_lock(path, this_process("the test"), options);
  ASSERT_TRUE(taken.lock);
  EXPECT_NE(taken.broken.find("heartbeat stopped"), std::string::npos) << taken.broken;

  // The holder's heartbeat thread refreshes the file's time.
  options.heartbeat_seconds = 0.05;
  const std::string own = scratch.file("own.lock");
  const LockAttempt held = try_take_lock(own, this_process("the test"), options);
  ASSERT_TRUE(held.lock);
  age_file(own, 1000.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LT(read_lock(own)->heartbeat_age, 5.0);
}

TEST(OutputLock, WaitingEndsWhenTheHolderReleases) {
  BatchScratch scratch("lock-wait");
  const std::string path = scratch.file("a.lock");
  LockAttempt first = try_take_lock(path, this_process("the first"));
  ASSERT_TRUE(first.lock);
  LockOptions options;
  options.poll_seconds = 0.02;
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    first.lock.reset();
  });
  int waits = 0;
  // The waiter poses as another process of this host: the test runner's parent.
  const WaitedLock waited =
      wait_for_lock(path, live_other_process(), options, [&](const LockHolder& holder) {
        ++waits;
        EXPECT_EQ(holder.purpose, "the first");
      });
  release.join();
  EXPECT_TRUE(waited.lock);
  EXPECT_TRUE(waited.waited);
  EXPECT_EQ(waits, 1);
}

TEST(OutputLock, AFileThatIsNotALockIsAnErrorNamingIt) {
  BatchScratch scratch("lock-bad");
  const std::string path = scratch.file("a.lock");
  write_file_atomically(path, "not json");
  try {
    try_take_lock(path, this_process("the test"));
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
  }
  write_file_atomically(path, R"({"host": "h", "pid": 1})");
  EXPECT_THROW(read_lock(path), Error);
}

TEST(RunLock, ShardsOfOneCountShareAFolderAndEverythingElseConflicts) {
  BatchScratch scratch("run-lock");
  const std::string out = scratch.file("out");
  std::vector<std::string> notes;
  const auto note = [&](const std::string& text) { notes.push_back(text); };
  const std::unique_ptr<OutputLock> one = lock_output_folder(out, Shard{1, 4}, "shard 1", note);
  const std::unique_ptr<OutputLock> two = lock_output_folder(out, Shard{2, 4}, "shard 2", note);
  EXPECT_EQ(one->path(), run_lock_path(out, Shard{1, 4}));
  EXPECT_TRUE(std::filesystem::exists(out + "/register-shard-2-of-4.lock"));

  // The locks above belong to this process; the conflicts are judged for another live one.
  const auto refused = [&](const Shard& shard, const std::string& lock_name) {
    const pid_t child = ::fork();
    if (child == 0) {
      try {
        lock_output_folder(out, shard, "the child", [](const std::string&) {});
      } catch (const Error& error) {
        const std::string message = error.what();
        ::_exit(message.find("in use by") != std::string::npos && message.find(lock_name) != std::string::npos ? 0
                                                                                                              : 2);
      }
      ::_exit(1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(refused(Shard{0, 1}, "register-shard-"), 0);
  EXPECT_EQ(refused(Shard{1, 4}, "register-shard-1-of-4.lock"), 0);
  EXPECT_EQ(refused(Shard{1, 8}, "register-shard-"), 0);
  EXPECT_EQ(refused(Shard{3, 4}, ""), 1);
  EXPECT_TRUE(notes.empty());

  // A whole run's lock left by an ended process is broken by the next run, with a note.
  write_lock(run_lock_path(out, Shard{0, 1}), ended_process());
  const std::unique_ptr<OutputLock> three = lock_output_folder(out, Shard{3, 4}, "shard 3", note);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("register.lock"), std::string::npos) << notes[0];
  EXPECT_FALSE(std::filesystem::exists(run_lock_path(out, Shard{0, 1})));
}

}  // namespace
}  // namespace varen::tools

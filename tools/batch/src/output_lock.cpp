#include "varen/tools/batch/output_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "varen/model/error.h"
#include "varen/tools/batch/utc_time.h"

namespace varen::tools {
namespace {

namespace fs = std::filesystem;

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown-host";
  return name;
}

// Field 22 of /proc/<pid>/stat (the process's start time after boot, in clock ticks); "" when
// there is no such process or no /proc.
std::string process_start_of(long pid) {
  std::ifstream file("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!file || !std::getline(file, stat)) return "";
  // The command name (field 2) is in parentheses and may contain spaces: count after the last ')'.
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return "";
  std::istringstream fields(stat.substr(close + 1));
  std::string field;
  for (int index = 3; index <= 22 && fields >> field; ++index)
    if (index == 22) return field;
  return "";
}

bool process_alive(long pid, const std::string& recorded_start) {
  const std::string start = process_start_of(pid);
  if (!start.empty()) return recorded_start.empty() || start == recorded_start;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

int environment_int(const char* name) {
  const char* value = std::getenv(name);
  return value ? std::atoi(value) : 0;
}

std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

double age_seconds(const struct stat& status) {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const double now_seconds = std::chrono::duration<double>(now).count();
  return now_seconds - (static_cast<double>(status.st_mtim.tv_sec) + 1e-9 * static_cast<double>(status.st_mtim.tv_nsec));
}

std::optional<std::string> read_text(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// A name in the lock's folder that no other process uses.
std::string private_name(const std::string& path, const LockHolder& self, const char* kind) {
  static std::atomic<int> counter{0};
  return path + "." + kind + "." + self.host + "." + std::to_string(self.pid) + "." + std::to_string(counter++);
}

}  // namespace

nlohmann::json LockHolder::to_json() const {
  return {{"host", host},       {"pid", pid},         {"process_start", process_start}, {"slurm_task", slurm_task},
          {"slurm_restart", slurm_restart}, {"purpose", purpose}, {"started", started}};
}

LockHolder LockHolder::from_json(const nlohmann::json& json, const std::string& source) {
  LockHolder holder;
  try {
    holder.host = json.at("host").get<std::string>();
    holder.pid = json.at("pid").get<long>();
    holder.process_start = json.at("process_start").get<std::string>();
    holder.slurm_task = json.at("slurm_task").get<std::string>();
    holder.slurm_restart = json.at("slurm_restart").get<int>();
    holder.purpose = json.at("purpose").get<std::string>();
    holder.started = json.at("started").get<std::string>();
  } catch (const nlohmann::json::exception& error) {
    throw file_error(source, std::string("not a lock file: ") + error.what());
  }
  return holder;
}

std::string LockHolder::describe() const {
  std::string text = "pid " + std::to_string(pid) + " on host " + host;
  if (!slurm_task.empty()) text += " (Slurm task " + slurm_task + ")";
  return text + ", since " + started + ": " + purpose;
}

LockHolder this_process(const std::string& purpose) {
  LockHolder self;
  self.host = host_name();
  self.pid = static_cast<long>(::getpid());
  self.process_start = process_start_of(self.pid);
  const std::string array_job = environment("SLURM_ARRAY_JOB_ID");
  if (!array_job.empty())
    self.slurm_task = array_job + "_" + environment("SLURM_ARRAY_TASK_ID");
  else
    self.slurm_task = environment("SLURM_JOB_ID");
  self.slurm_restart = environment_int("SLURM_RESTART_COUNT");
  self.purpose = purpose;
  self.started = utc_now();
  return self;
}

std::string holder_gone(const LockHolder& holder, const LockHolder& self, double heartbeat_age,
                        const LockOptions& options) {
  if (holder.host == self.host && holder.pid == self.pid && holder.process_start == self.process_start) return "";
  // Slurm runs one instance of a task at a time: an earlier run of this very task was killed.
  if (!holder.slurm_task.empty() && holder.slurm_task == self.slurm_task && holder.slurm_restart < self.slurm_restart)
    return "its Slurm task " + holder.slurm_task + " was requeued and runs again here";
  if (holder.host == self.host && !process_alive(holder.pid, holder.process_start))
    return "process " + std::to_string(holder.pid) + " on this host has ended";
  if (heartbeat_age > options.stale_after_seconds)
    return "its heartbeat stopped " + std::to_string(static_cast<long>(heartbeat_age)) + " s ago";
  return "";
}

struct OutputLock::State {
  std::string path;
  ino_t inode = 0;
  std::mutex mutex;
  std::condition_variable stop_requested;
  bool stopping = false;
  std::thread heartbeat;
};

OutputLock::OutputLock(std::unique_ptr<State> state) : state_(std::move(state)) {}

OutputLock::~OutputLock() {
  {
    std::lock_guard<std::mutex> guard(state_->mutex);
    state_->stopping = true;
  }
  state_->stop_requested.notify_all();
  if (state_->heartbeat.joinable()) state_->heartbeat.join();
  // Only our own file: a process that judged us stale may have replaced it.
  struct stat status {};
  if (::stat(state_->path.c_str(), &status) == 0 && status.st_ino == state_->inode) ::unlink(state_->path.c_str());
}

const std::string& OutputLock::path() const { return state_->path; }

std::optional<HeldLock> read_lock(const std::string& path) {
  struct stat status {};
  if (::stat(path.c_str(), &status) != 0) return std::nullopt;
  const std::optional<std::string> text = read_text(path);
  if (!text) return std::nullopt;
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception&) {
    throw file_error(path, "not a lock file (not JSON); delete it if no run uses this folder");
  }
  return HeldLock{LockHolder::from_json(json, path), age_seconds(status)};
}

bool break_lock(const std::string& path, const LockHolder& holder) {
  const LockHolder self = this_process("breaking a stale lock");
  const std::string aside = private_name(path, self, "stale");
  if (::rename(path.c_str(), aside.c_str()) != 0) return false;  // Gone, or another process broke it first.
  const std::optional<std::string> text = read_text(aside);
  bool same = false;
  try {
    same = text && LockHolder::from_json(nlohmann::json::parse(*text), aside).to_json() == holder.to_json();
  } catch (const std::exception&) {
    same = false;
  }
  // Another process replaced the stale lock between our look and the rename: give its lock back
  // (unless a third has taken the name meanwhile).
  if (!same) ::link(aside.c_str(), path.c_str());
  ::unlink(aside.c_str());
  return same;
}

LockAttempt try_take_lock(const std::string& path, const LockHolder& self, const LockOptions& options) {
  std::error_code error;
  fs::create_directories(fs::path(path).parent_path(), error);
  if (error) throw file_error(path, "cannot create the lock's folder: " + error.message());
  LockAttempt attempt;
  // A few rounds: a lock may vanish or be broken between our attempts.
  for (int round = 0; round < 8; ++round) {
    const std::string temporary = private_name(path, self, "new");
    {
      std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
      file << self.to_json().dump() << "\n";
      if (!file.flush()) {
        ::unlink(temporary.c_str());
        throw file_error(path, "cannot write a lock file next to it");
      }
    }
    const int linked = ::link(temporary.c_str(), path.c_str());
    const int link_errno = errno;
    struct stat status {};
    // NFS may report a failed link that happened: the link count of our file tells.
    const bool taken = (linked == 0 || link_errno != EEXIST) && ::stat(temporary.c_str(), &status) == 0 &&
                       status.st_nlink == 2;
    ::unlink(temporary.c_str());
    if (taken) {
      auto state = std::make_unique<OutputLock::State>();
      state->path = path;
      state->inode = status.st_ino;
      OutputLock::State* raw = state.get();
      const double period = options.heartbeat_seconds;
      raw->heartbeat = std::thread([raw, period] {
        std::unique_lock<std::mutex> guard(raw->mutex);
        while (!raw->stop_requested.wait_for(guard, std::chrono::duration<double>(period), [raw] { return raw->stopping; }))
          ::utimensat(AT_FDCWD, raw->path.c_str(), nullptr, 0);
      });
      attempt.lock.reset(new OutputLock(std::move(state)));
      return attempt;
    }
    if (linked != 0 && link_errno != EEXIST)
      throw file_error(path, std::string("cannot create the lock: ") + std::strerror(link_errno));
    const std::optional<HeldLock> held = read_lock(path);
    if (!held) continue;
    const std::string gone = holder_gone(held->holder, self, held->heartbeat_age, options);
    if (gone.empty()) {
      attempt.holder = held->holder;
      return attempt;
    }
    if (break_lock(path, held->holder)) attempt.broken = held->holder.describe() + ": " + gone;
  }
  throw file_error(path, "could not take the lock in 8 attempts (other processes keep taking and breaking it)");
}

WaitedLock wait_for_lock(const std::string& path, const LockHolder& self, const LockOptions& options,
                         const std::function<void(const LockHolder&)>& on_wait) {
  WaitedLock result;
  while (true) {
    LockAttempt attempt = try_take_lock(path, self, options);
    if (attempt.lock) {
      result.lock = std::move(attempt.lock);
      result.broken = attempt.broken;
      return result;
    }
    if (!result.waited && on_wait) on_wait(attempt.holder);
    result.waited = true;
    std::this_thread::sleep_for(std::chrono::duration<double>(options.poll_seconds));
  }
}

}  // namespace varen::tools

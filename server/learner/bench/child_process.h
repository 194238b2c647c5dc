// Child processes of the learner benchmarks (ubsrl-learner, ubsrl-actor, the ingest bench's
// own synthetic actors) and what /proc says about them.
//
// Children are started with posix_spawn, which runs no fork handlers and execs at once, so
// it is safe after gRPC has started threads. Each child's stderr goes to a log file (its
// last lines are shown when it fails); stdout is inherited. A child is stopped by its pid
// (SIGTERM, then SIGKILL after a timeout) and always reaped: ~ChildProcess kills and reaps
// one still running. Not thread-safe: one owner thread.
#ifndef UBSRL_SERVER_LEARNER_BENCH_CHILD_PROCESS_H_
#define UBSRL_SERVER_LEARNER_BENCH_CHILD_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace ubsrl::learner::bench {

class ChildProcess {
 public:
  // Starts argv[0] (a path) with `argv`, its stderr appended to `log_path`.
  static absl::StatusOr<std::unique_ptr<ChildProcess>> Spawn(const std::vector<std::string>& argv,
                                                             const std::string& log_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  // The exit code once it has exited (128 + n for signal n); nullopt while it runs.
  std::optional<int> Poll();
  // Sends SIGTERM once (a second one would kill a process whose first one restored the
  // default action, common/stop_signal.h), unless it already exited.
  void Terminate();
  // Terminate(), then waits up to `timeout` for the exit, then SIGKILLs it. Returns the exit
  // code as Poll() does.
  int Stop(std::chrono::milliseconds timeout);
  // The last `lines` lines of its stderr log.
  std::string LogTail(int lines = 5) const;

 private:
  ChildProcess(pid_t pid, std::string log_path) : pid_(pid), log_path_(std::move(log_path)) {}

  pid_t pid_;
  std::string log_path_;
  bool terminated_ = false;
  std::optional<int> exit_code_;
};

// Terminate() every child first (so they stop together), then Stop(timeout) each: their
// exit codes.
std::vector<int> StopAll(const std::vector<std::unique_ptr<ChildProcess>>& children,
                         std::chrono::milliseconds timeout);

// CPU seconds (user + system) process `pid` has used: utime + stime of /proc/PID/stat.
absl::StatusOr<double> CpuSeconds(pid_t pid);
// The summed CPU seconds of `children` (one that cannot be read counts 0).
double CpuSeconds(const std::vector<std::unique_ptr<ChildProcess>>& children);
// A memory figure of /proc/PID/status in bytes: "VmHWM" (the peak resident set), "VmRSS".
absl::StatusOr<int64_t> MemoryBytes(pid_t pid, const std::string& field);
// The directory of this executable: build/bin, where every ubsrl binary is.
std::string ExecutableDir();
// The model name of this machine's CPU (/proc/cpuinfo), with its family and model numbers.
std::string CpuModel();

// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  static absl::StatusOr<std::unique_ptr<TempDir>> Create(const std::string& prefix);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  explicit TempDir(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

}  // namespace ubsrl::learner::bench

#endif  // UBSRL_SERVER_LEARNER_BENCH_CHILD_PROCESS_H_

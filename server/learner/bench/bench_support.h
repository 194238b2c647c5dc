// What the learner benchmarks share around their child processes (common/child_process.h:
// ubsrl-learner, ubsrl-actor, the ingest bench's own synthetic actors): each child with the
// log its stdout and stderr go to, stopping several at once, what /proc says about a
// process, the CPU's name, and a temporary directory. Not thread-safe: one owner thread.
#ifndef UBSRL_SERVER_LEARNER_BENCH_BENCH_SUPPORT_H_
#define UBSRL_SERVER_LEARNER_BENCH_BENCH_SUPPORT_H_

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "common/child_process.h"

namespace ubsrl::learner::bench {

struct Child {
  // Starts argv[0] (a path) with `argv`, its stdout and stderr appended to `log`.
  static absl::StatusOr<Child> Spawn(const std::vector<std::string>& argv, const std::string& log);
  // The last `lines` lines of its log.
  std::string LogTail(int lines = 5) const;

  ChildProcess process;
  std::string log;
};

// SIGTERM to every child first, so that they stop together, and only once (a second one
// kills a process whose first one restored the default action, common/stop_signal.h); then
// up to `timeout` for each to exit, and SIGKILL for what still runs. Their exit codes.
std::vector<int> StopAll(std::vector<Child>& children, std::chrono::milliseconds timeout);

// CPU seconds (user + system) process `pid` has used: utime + stime of /proc/PID/stat.
absl::StatusOr<double> CpuSeconds(pid_t pid);
// The summed CPU seconds of `children` (one that cannot be read counts 0).
double CpuSeconds(const std::vector<Child>& children);
// A memory figure of /proc/PID/status in bytes: "VmHWM" (the peak resident set), "VmRSS".
absl::StatusOr<int64_t> MemoryBytes(pid_t pid, const std::string& field);
// The model name of this machine's CPU (/proc/cpuinfo), its family and model numbers and
// the logical CPUs online.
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

#endif  // UBSRL_SERVER_LEARNER_BENCH_BENCH_SUPPORT_H_

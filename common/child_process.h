// Child processes (the learner and actors `ubsrl train` starts on loopback, the processes
// benchmarks start): spawned with posix_spawn in the caller's process group (so a Ctrl-C at
// the terminal reaches them too), stdout/stderr to a file or inherited, stopped by pid only;
// a child starts with no blocked signals and default SIGINT/SIGTERM/SIGPIPE handling.
// Not thread-safe.
#ifndef UBSRL_COMMON_CHILD_PROCESS_H_
#define UBSRL_COMMON_CHILD_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace ubsrl {

class ChildProcess {
 public:
  // Starts `argv[0]` (a path) with `argv`. `log`: stdout and stderr go to this file
  // (appended); empty: inherited.
  static absl::StatusOr<ChildProcess> Spawn(const std::vector<std::string>& argv,
                                            const std::string& log);

  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  // Kills (SIGKILL) and reaps a child still running: nothing outlives the tool.
  ~ChildProcess();

  pid_t pid() const { return pid_; }
  // The exit code once it ended (128 + signal when killed), without waiting; nullopt while
  // it runs.
  std::optional<int> Poll();
  // Waits up to `timeout` for it to end.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  // Sends `signal` if it still runs.
  void Signal(int signal);
  // SIGTERM, then SIGKILL after `grace`; returns the exit code.
  int Stop(std::chrono::milliseconds grace);

 private:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}

  pid_t pid_ = -1;
  std::optional<int> code_;
};

// The directory of this executable (/proc/self/exe), where its sibling binaries are.
std::string ExecutableDir();

}  // namespace ubsrl

#endif  // UBSRL_COMMON_CHILD_PROCESS_H_

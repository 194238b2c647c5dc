// Clean stop on SIGINT/SIGTERM for a process's main loop (the local trainer, the actor): the
// handler only sets a lock-free atomic flag, which the loop polls once per step; the loop then
// finishes its work (final checkpoint, last batches) and returns.
#ifndef UBSRL_COMMON_STOP_SIGNAL_H_
#define UBSRL_COMMON_STOP_SIGNAL_H_

namespace ubsrl {

// What a signal after the first does.
enum class LaterSignals {
  // The first signal restores the default action, so a second Ctrl-C kills an interactive
  // process (the local trainer, the tool) that does not stop quickly enough.
  kKill,
  // Every signal only requests the stop, also after the scope ends, until the process exits
  // (the handlers are not restored). For the learner and the actor, whose stop is bounded (a
  // checkpoint, the last batches) and which may get the same stop twice, the second one perhaps
  // while they exit: a terminal's SIGINT to the process group and the SIGTERM that `ubsrl
  // train` forwards, or a service manager's SIGTERM and a repeated one. A hung process is for
  // SIGKILL (systemd's TimeoutStopSec, docker's stop timeout).
  kRequestStopUntilExit,
};

// While alive, SIGINT and SIGTERM request a stop instead of ending the process; the previous
// handlers come back on destruction (not with kRequestStopUntilExit). One instance at a time
// (CHECKed). Clears the flag on construction.
class StopSignalScope {
 public:
  explicit StopSignalScope(LaterSignals later = LaterSignals::kKill);
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;

 private:
  LaterSignals later_;
};

// Whether a stop was requested (by a signal or RequestStop()). Async-signal-safe, O(1).
bool StopRequested();
// Requests a stop as a signal would (for tests and embedding code). Async-signal-safe.
void RequestStop();

}  // namespace ubsrl

#endif  // UBSRL_COMMON_STOP_SIGNAL_H_

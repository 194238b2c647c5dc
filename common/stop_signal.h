// Clean stop on SIGINT/SIGTERM for a process's main loop (the local trainer, the actor): the
// handler only sets a lock-free atomic flag, which the loop polls once per step; the loop then
// finishes its work (final checkpoint, last batches) and returns. The first signal also
// restores the default action, so a second Ctrl-C kills a process that does not stop quickly
// enough.
#ifndef UBSRL_COMMON_STOP_SIGNAL_H_
#define UBSRL_COMMON_STOP_SIGNAL_H_

namespace ubsrl {

// While alive, SIGINT and SIGTERM request a stop instead of ending the process; the previous
// handlers come back on destruction. One instance at a time (CHECKed). Clears the flag on
// construction.
class StopSignalScope {
 public:
  StopSignalScope();
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;
};

// Whether a stop was requested (by a signal or RequestStop()). Async-signal-safe, O(1).
bool StopRequested();
// Requests a stop as a signal would (for tests and embedding code). Async-signal-safe.
void RequestStop();

}  // namespace ubsrl

#endif  // UBSRL_COMMON_STOP_SIGNAL_H_

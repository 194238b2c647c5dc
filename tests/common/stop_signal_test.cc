#include "common/stop_signal.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

namespace ubsrl {
namespace {

// Runs `body` in a forked child and returns its wait status, so a signal that kills the
// process kills only the child. The child exits 0 when `body` returns.
template <typename Body>
int InChild(Body body) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    body();
    _exit(0);
  }
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  return status;
}

TEST_CASE("a signal inside a StopSignalScope requests the stop and does not end the process",
          "[stop_signal]") {
  for (LaterSignals later : {LaterSignals::kKill, LaterSignals::kRequestStopUntilExit}) {
    const int status = InChild([later] {
      StopSignalScope scope(later);
      if (StopRequested()) _exit(10);  // cleared on construction
      raise(SIGTERM);
      if (!StopRequested()) _exit(11);
    });
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
  }
}

TEST_CASE("with kRequestStopUntilExit later signals are not fatal, also after the scope",
          "[stop_signal]") {
  // The learner's case: the terminal's SIGINT to the group, then the SIGTERM `ubsrl train`
  // forwards, perhaps after the learner has written its checkpoint and is exiting.
  const int status = InChild([] {
    {
      StopSignalScope scope(LaterSignals::kRequestStopUntilExit);
      raise(SIGINT);
      raise(SIGTERM);
      raise(SIGTERM);
      if (!StopRequested()) _exit(11);
    }
    raise(SIGTERM);  // while the process exits
  });
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("with kKill the second signal takes the default action", "[stop_signal]") {
  const int status = InChild([] {
    StopSignalScope scope(LaterSignals::kKill);
    raise(SIGINT);
    raise(SIGINT);
  });
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGINT);
}

TEST_CASE("with kKill the previous handlers come back when the scope ends", "[stop_signal]") {
  const int status = InChild([] {
    { StopSignalScope scope(LaterSignals::kKill); }
    raise(SIGTERM);
  });
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM);
}

}  // namespace
}  // namespace ubsrl

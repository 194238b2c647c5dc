#include "common/stop_signal.h"

#include <signal.h>

#include <atomic>

#include "common/check.h"

namespace ubsrl {
namespace {

std::atomic<bool> stop_requested{false};
std::atomic<bool> scope_active{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

struct sigaction previous_int, previous_term;

void OnSignal(int) { stop_requested.store(true, std::memory_order_relaxed); }

}  // namespace

StopSignalScope::StopSignalScope(LaterSignals later) : later_(later) {
  UBSRL_CHECK(!scope_active.exchange(true), "only one StopSignalScope at a time");
  stop_requested.store(false, std::memory_order_relaxed);
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = later == LaterSignals::kKill ? SA_RESETHAND : 0;
  UBSRL_CHECK(sigaction(SIGINT, &action, &previous_int) == 0, "sigaction(SIGINT)");
  UBSRL_CHECK(sigaction(SIGTERM, &action, &previous_term) == 0, "sigaction(SIGTERM)");
}

StopSignalScope::~StopSignalScope() {
  if (later_ == LaterSignals::kKill) {
    sigaction(SIGINT, &previous_int, nullptr);
    sigaction(SIGTERM, &previous_term, nullptr);
  }
  scope_active.store(false);
}

bool StopRequested() { return stop_requested.load(std::memory_order_relaxed); }

void RequestStop() { stop_requested.store(true, std::memory_order_relaxed); }

}  // namespace ubsrl

#include "common/concurrency/futex.h"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

#include "common/check.h"

namespace ubsrl::concurrency::internal {
namespace {

// The kernel reads the atomic's object representation, as libstdc++'s own atomic wait does.
static_assert(sizeof(std::atomic<uint32_t>) == sizeof(uint32_t));
static_assert(std::atomic<uint32_t>::is_always_lock_free);

uint32_t* Address(const std::atomic<uint32_t>& word) {
  return reinterpret_cast<uint32_t*>(const_cast<std::atomic<uint32_t>*>(&word));
}

}  // namespace

void FutexWait(const std::atomic<uint32_t>& word, uint32_t expected,
               std::chrono::nanoseconds timeout) {
  if (timeout <= std::chrono::nanoseconds::zero()) return;
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  timespec relative{};
  relative.tv_sec = static_cast<time_t>(seconds.count());
  relative.tv_nsec = static_cast<long>((timeout - seconds).count());
  // FUTEX_WAIT takes a relative timeout on CLOCK_MONOTONIC (the steady clock).
  if (syscall(SYS_futex, Address(word), FUTEX_WAIT_PRIVATE, expected, &relative, nullptr, 0) == 0) {
    return;
  }
  // EAGAIN: the value was not `expected`; ETIMEDOUT; EINTR: a signal. Others are bugs.
  UBSRL_CHECK(errno == EAGAIN || errno == ETIMEDOUT || errno == EINTR, "FUTEX_WAIT failed");
}

void FutexWakeOne(const std::atomic<uint32_t>& word) {
  UBSRL_CHECK(syscall(SYS_futex, Address(word), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0) >= 0,
              "FUTEX_WAKE failed");
}

}  // namespace ubsrl::concurrency::internal

// A Linux futex on a 32-bit atomic, with the timeout that std::atomic::wait lacks. Internal
// to common/concurrency: the queue's consumer sleeps on it; <linux/futex.h> stays in futex.cc.
//
// Contract: process-private futexes (FUTEX_PRIVATE_FLAG). Neither call orders memory: the
// caller's atomics carry the data, the futex only parks and unparks the thread.
#ifndef UBSRL_COMMON_CONCURRENCY_FUTEX_H_
#define UBSRL_COMMON_CONCURRENCY_FUTEX_H_

#include <atomic>
#include <chrono>
#include <cstdint>

namespace ubsrl::concurrency::internal {

// Sleeps while `word` holds `expected`, for at most `timeout` (steady clock). Returns when
// woken, when the time is up, on a signal, or at once when `word` != `expected`. Returns
// early for no reason now and then: the caller re-checks its own condition.
void FutexWait(const std::atomic<uint32_t>& word, uint32_t expected,
               std::chrono::nanoseconds timeout);

// Wakes one thread sleeping in FutexWait on `word`; nothing if none sleeps. One syscall.
void FutexWakeOne(const std::atomic<uint32_t>& word);

}  // namespace ubsrl::concurrency::internal

#endif  // UBSRL_COMMON_CONCURRENCY_FUTEX_H_

// The project's mutex: std::mutex with Abseil's thread-safety annotations (ABSL_GUARDED_BY
// and friends work on it as on absl::Mutex) and absl::Mutex's Await: a waiter's condition is
// re-checked whenever the mutex is released. Why not absl::Mutex itself: Debian's libabsl is
// not built with ThreadSanitizer, so its locking is invisible to the sanitizer build and
// every member it guards would be reported as racy; std::mutex goes through pthread, which the
// sanitizer understands. Lock and Unlock are the only blocking calls; no allocation.
#ifndef UBSRL_COMMON_CONCURRENCY_MUTEX_H_
#define UBSRL_COMMON_CONCURRENCY_MUTEX_H_

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "absl/base/thread_annotations.h"

namespace ubsrl {

class ABSL_LOCKABLE Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  void Lock() ABSL_EXCLUSIVE_LOCK_FUNCTION() { mu_.lock(); }
  // Wakes the threads waiting in AwaitWithTimeout, which re-check their conditions.
  void Unlock() ABSL_UNLOCK_FUNCTION() {
    const bool wake = waiters_ > 0;
    mu_.unlock();
    if (wake) changed_.notify_all();
  }

  // With the mutex held: waits until `ready()` (evaluated with the mutex held) is true or
  // `timeout` has passed; returns ready(). Returns with the mutex held.
  template <typename Ready>
  bool AwaitWithTimeout(Ready ready, std::chrono::nanoseconds timeout)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(this) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    std::unique_lock<std::mutex> lock(mu_, std::adopt_lock);
    ++waiters_;
    while (!ready()) {
      if (changed_.wait_until(lock, until) == std::cv_status::timeout) break;
    }
    --waiters_;
    lock.release();  // the caller's lock keeps holding it
    return ready();
  }

 private:
  std::mutex mu_;
  std::condition_variable changed_;
  int waiters_ = 0;  // guarded by mu_
};

// Holds a Mutex for its scope.
class ABSL_SCOPED_LOCKABLE MutexLock {
 public:
  explicit MutexLock(Mutex* mu) ABSL_EXCLUSIVE_LOCK_FUNCTION(mu) : mu_(mu) { mu_->Lock(); }
  ~MutexLock() ABSL_UNLOCK_FUNCTION() { mu_->Unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex* mu_;
};

}  // namespace ubsrl

#endif  // UBSRL_COMMON_CONCURRENCY_MUTEX_H_

// Reconnect delays: exponential backoff with full jitter (the "Full Jitter" of Brooker,
// "Exponential Backoff And Jitter", AWS 2015). Attempt n (0, 1, ...) after a failure waits a
// uniform draw from [0, min(cap, initial * 2^n)]; Reset() after a good connection starts
// over at n = 0. Full jitter spreads the reconnects of many actors after a learner restart.
// Not thread-safe; O(1), no allocation.
#ifndef UBSRL_ACTORS_BACKOFF_H_
#define UBSRL_ACTORS_BACKOFF_H_

#include <chrono>

#include "common/rng.h"

namespace ubsrl::actor {

struct BackoffOptions {
  std::chrono::milliseconds initial{100};
  std::chrono::milliseconds cap{5000};
};

class Backoff {
 public:
  explicit Backoff(const BackoffOptions& options = {}) : options_(options) {}

  // The upper bound of the next delay: min(cap, initial * 2^attempt).
  std::chrono::milliseconds Ceiling() const;
  // The delay before the next attempt, drawn from [0, Ceiling()]; counts the attempt.
  std::chrono::milliseconds Next(Rng& rng);
  void Reset() { attempt_ = 0; }
  int attempt() const { return attempt_; }

 private:
  BackoffOptions options_;
  int attempt_ = 0;
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_BACKOFF_H_

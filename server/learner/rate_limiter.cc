#include "server/learner/rate_limiter.h"

#include <algorithm>

#include "common/check.h"

namespace ubsrl::learner {

RateLimiter::RateLimiter(int64_t update_after, int64_t update_every, int64_t tolerance_rounds)
    : update_after_(std::max<int64_t>(update_after, 1)),
      update_every_(update_every),
      tolerance_rounds_(tolerance_rounds) {
  UBSRL_CHECK(update_every >= 1 && tolerance_rounds >= 0, "RateLimiter arguments");
}

int64_t RateLimiter::RoundsDue(int64_t env_steps) const {
  if (env_steps < update_after_) return 0;
  // Multiples of update_every in [update_after, env_steps].
  const int64_t first = (update_after_ + update_every_ - 1) / update_every_;
  return std::max<int64_t>(env_steps / update_every_ - first + 1, 0);
}

}  // namespace ubsrl::learner

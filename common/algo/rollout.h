// One on-policy rollout as the on-policy algorithms (ppo_lag, cpo) receive it: every joint
// transition of the rollout as the columns of one batch (transition.h's layout; weights all
// 1), in the order they were inserted, and each row's successor in its trajectory (gae.h).
#ifndef UBSRL_COMMON_ALGO_ROLLOUT_H_
#define UBSRL_COMMON_ALGO_ROLLOUT_H_

#include <cstdint>
#include <span>

#include "common/algo/transition.h"

namespace ubsrl::algo {

struct Rollout {
  Batch batch;
  // successor[t]: the row acted from row t's next state (> t), or -1 when row t ends its
  // trajectory within the rollout (terminal, timeout, or the rollout ends first).
  std::span<const int32_t> successor;
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_ROLLOUT_H_

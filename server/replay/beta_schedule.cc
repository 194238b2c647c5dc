#include "server/replay/beta_schedule.h"

#include "common/check.h"

namespace ubsrl::replay {

BetaSchedule::BetaSchedule(double beta0, uint64_t anneal_steps)
    : beta0_(beta0), anneal_steps_(anneal_steps) {
  UBSRL_CHECK(beta0 >= 0.0 && beta0 <= 1.0, "BetaSchedule beta0 must be in [0, 1]");
}

double BetaSchedule::At(uint64_t step) const {
  if (step >= anneal_steps_) return 1.0;
  const double fraction = static_cast<double>(step) / static_cast<double>(anneal_steps_);
  return beta0_ + (1.0 - beta0_) * fraction;
}

}  // namespace ubsrl::replay

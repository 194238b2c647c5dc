// Importance-sampling exponent schedule of prioritized replay (Schaul et al. 2016, Sec. 3.4):
// beta rises linearly from beta0 at step 0 to 1 at step `anneal_steps`, then stays at 1.
// Immutable; safe to share. O(1), no allocation.
#ifndef UBSRL_SERVER_REPLAY_BETA_SCHEDULE_H_
#define UBSRL_SERVER_REPLAY_BETA_SCHEDULE_H_

#include <cstdint>

#include "server/replay/replay_config.h"

namespace ubsrl::replay {

class BetaSchedule {
 public:
  // beta0 in [0, 1] (CHECKed; ReplayConfig::Validate() reports it at run time).
  // anneal_steps == 0 gives beta = 1 at every step.
  BetaSchedule(double beta0, uint64_t anneal_steps);
  explicit BetaSchedule(const ReplayConfig& config)
      : BetaSchedule(config.beta0, config.beta_anneal_steps) {}

  // beta at learner step `step`, in [beta0, 1].
  double At(uint64_t step) const;

 private:
  double beta0_;
  uint64_t anneal_steps_;
};

}  // namespace ubsrl::replay

#endif  // UBSRL_SERVER_REPLAY_BETA_SCHEDULE_H_

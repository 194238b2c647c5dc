#include "common/algo/update_schedule.h"

namespace ubsrl::algo {

bool AlgorithmIsOnPolicy(std::string_view algo) { return algo == "ppo_lag" || algo == "cpo"; }

bool UpdateDueAfter(const proto::TrainConfig& config, int64_t t) {
  if (t <= 0) return false;
  if (AlgorithmIsOnPolicy(config.algorithm().algo())) {
    const int64_t rollout = config.algorithm().rollout_steps();
    return rollout > 0 && t % rollout == 0;
  }
  return t >= config.update_after() && t % config.update_every() == 0;
}

bool ActingChangesAfter(const proto::TrainConfig& config, int64_t t) {
  if (t <= 0) return false;
  return UpdateDueAfter(config, t) || t == config.start_steps() || t == config.steps() ||
         (config.checkpoint_every() > 0 && t % config.checkpoint_every() == 0);
}

}  // namespace ubsrl::algo

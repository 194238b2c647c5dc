// Deterministic evaluation of the current policy on a scenario instance of its own (the
// training env is left mid-episode): `episodes` episodes with explore = false and the same
// seeds every time (EvalEpisodeSeed), reporting the paper's outcome rates (Table 3), return,
// cost and the recovery figures of RecoveryStats.
// Not thread-safe; the policy is only used through Act().
#ifndef UBSRL_SERVER_TRAINER_EVALUATOR_H_
#define UBSRL_SERVER_TRAINER_EVALUATOR_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "common/algo/transition.h"
#include "common/policy/policy.h"
#include "server/trainer/recovery_stats.h"
#include "sim/scenario.h"

namespace ubsrl::trainer {

struct EvalResult {
  int episodes = 0;
  double success_rate = 0.0, risk_rate = 0.0, timeout_rate = 0.0;
  double mean_return = 0.0;  // per episode, summed over robots and steps
  double mean_cost = 0.0;    // per episode, summed over robots and steps
  double mean_steps = 0.0;
  RecoverySummary recovery;
};

class Evaluator {
 public:
  // `scenario` must have the training env's robot count and sizes; `run_seed` is
  // TrainConfig.seed; `trigger_threshold` is m. episodes >= 1.
  Evaluator(std::unique_ptr<sim::Scenario> scenario, int episodes, uint64_t run_seed,
            double trigger_threshold);

  // Runs the episodes with `policy` deterministic (explore = false; K = 1 env). O(episodes *
  // max_steps) steps.
  EvalResult Run(policy::Policy& policy);

 private:
  std::unique_ptr<sim::Scenario> scenario_;
  int episodes_;
  uint64_t run_seed_;
  RecoveryStats recovery_;
  std::vector<float> obs_, triggers_, actions_;
  std::vector<algo::Tier> tiers_;
};

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_EVALUATOR_H_

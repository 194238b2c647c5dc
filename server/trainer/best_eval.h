// The run's best safe evaluation: what LocalTrainer keeps in best.pb. A training run can
// relapse near its end (measured: circle and formation_circle runs whose last evaluation was
// over the budget after many safe ones), so the policy a user wants is often not the last.
//
// Rule: an evaluation qualifies when its mean episode cost (summed over robots) is within
// `budget`, and it replaces the current best only when its mean return is strictly higher
// (the earliest of equal ones stays). A NaN cost or return never qualifies.
#ifndef UBSRL_SERVER_TRAINER_BEST_EVAL_H_
#define UBSRL_SERVER_TRAINER_BEST_EVAL_H_

#include <cmath>
#include <cstdint>
#include <optional>

namespace ubsrl::trainer {

struct BestEval {
  int64_t env_steps = 0;
  double mean_return = 0.0;
  double mean_cost = 0.0;
};

// Whether `candidate` becomes the best, given the best so far (none: nullopt).
inline bool ImprovesBest(const BestEval& candidate, double budget,
                         const std::optional<BestEval>& best) {
  if (!(candidate.mean_cost <= budget) || std::isnan(candidate.mean_return)) {
    return false;
  }
  return !best || candidate.mean_return > best->mean_return;
}

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_BEST_EVAL_H_

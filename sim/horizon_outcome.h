// The outcome rule of the Safety-Gymnasium ports (circle, goal, button), whose episodes run
// to the horizon: risk when the episode cost exceeds the cost limit, else success when the
// task was achieved at least once, else timeout.
#ifndef UBSRL_SIM_HORIZON_OUTCOME_H_
#define UBSRL_SIM_HORIZON_OUTCOME_H_

#include "sim/scenario.h"

namespace ubsrl::sim {

inline Outcome HorizonOutcome(double episode_cost, double cost_limit, bool achieved) {
  if (episode_cost > cost_limit) return Outcome::kRisk;
  return achieved ? Outcome::kSuccess : Outcome::kTimeout;
}

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_HORIZON_OUTCOME_H_

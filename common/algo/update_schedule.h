// When the learning loop changes how the local trainer acts, as a function of the env step
// count alone (server/trainer/learning_loop.cc takes its update rounds by it). The actor
// process follows it in a lockstep experiment (docs/distributed.md): it waits, after each
// env step at which acting changes, for the learner's snapshot of that step, so that it acts
// as the one-process trainer acts. A small library of its own: the actor links it without the
// learner code of ubsrl_algo.
#ifndef UBSRL_COMMON_ALGO_UPDATE_SCHEDULE_H_
#define UBSRL_COMMON_ALGO_UPDATE_SCHEDULE_H_

#include <cstdint>
#include <string_view>

#include "ubsrl/config.pb.h"

namespace ubsrl::algo {

// Whether algorithm `algo` learns on-policy from rollouts (ppo_lag, cpo): no replay store.
bool AlgorithmIsOnPolicy(std::string_view algo);

// Whether an update follows env step t (t = 1, 2, ... counted over the run): off-policy, a
// round of the stores' updates at every multiple of update_every from update_after on (the
// local trainer's schedule, which the learner's rate limiter keeps); on-policy, a rollout's
// update at every multiple of algorithm.rollout_steps (when no row was dropped as stale,
// which holds for the local trainer and a lockstep actor).
bool UpdateDueAfter(const proto::TrainConfig& config, int64_t t);

// Whether acting changes after env step t: an update follows it, it ends the uniform random
// warm-up (t == start_steps), a checkpoint follows it (a multiple of checkpoint_every), after
// which the local trainer re-seeds its acting stream, or it is the run's last (t == steps).
bool ActingChangesAfter(const proto::TrainConfig& config, int64_t t);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_UPDATE_SCHEDULE_H_

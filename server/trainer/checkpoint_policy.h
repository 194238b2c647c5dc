// The policy a checkpoint holds, rebuilt for playing it: the scenario its config names and
// the algorithm with the saved networks (what `ubsrl eval` runs, from checkpoint.pb or best.pb).
#ifndef UBSRL_SERVER_TRAINER_CHECKPOINT_POLICY_H_
#define UBSRL_SERVER_TRAINER_CHECKPOINT_POLICY_H_

#include <memory>

#include "absl/status/statusor.h"
#include "common/algo/algorithm.h"
#include "sim/scenario.h"
#include "ubsrl/checkpoint.pb.h"

namespace ubsrl::trainer {

// The algorithm's sizes for a scenario.
algo::EnvDims EnvDimsOf(const sim::ScenarioSpec& spec);

struct CheckpointPolicy {
  std::unique_ptr<sim::Scenario> scenario;
  std::unique_ptr<algo::Algorithm> algorithm;
};

// Errors: the config's scenario cannot be made ("checkpoint config: ..."), its algorithm
// config is invalid (the validation message), or the saved state does not fit it
// ("checkpoint: ...").
absl::StatusOr<CheckpointPolicy> LoadCheckpointPolicy(const proto::Checkpoint& checkpoint);

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_CHECKPOINT_POLICY_H_

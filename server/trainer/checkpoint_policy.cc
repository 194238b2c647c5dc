#include "server/trainer/checkpoint_policy.h"

#include <string>
#include <utility>

#include "common/status.h"
#include "sim/registry.h"

namespace ubsrl::trainer {

algo::EnvDims EnvDimsOf(const sim::ScenarioSpec& spec) {
  return {.robots = spec.num_robots,
          .obs = spec.obs_dim,
          .state = spec.state_dim,
          .action = spec.action_dim};
}

absl::StatusOr<CheckpointPolicy> LoadCheckpointPolicy(const proto::Checkpoint& checkpoint) {
  const proto::TrainConfig& config = checkpoint.config();
  auto scenario = sim::MakeScenario(config.scenario(), {.num_robots = config.robots()});
  if (!scenario.ok()) return WithContext("checkpoint config", scenario.status());
  auto algorithm =
      algo::MakeAlgorithm(config.algorithm(), EnvDimsOf((*scenario)->spec()), config.seed(),
                          /*tier_thread=*/false);  // acting only: no update rounds
  if (!algorithm.ok()) return algorithm.status();
  UBSRL_RETURN_IF_ERROR(WithContext("checkpoint", (*algorithm)->Load(checkpoint.algorithm())));
  return CheckpointPolicy{.scenario = *std::move(scenario), .algorithm = *std::move(algorithm)};
}

}  // namespace ubsrl::trainer

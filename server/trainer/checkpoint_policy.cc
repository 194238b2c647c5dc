#include "server/trainer/checkpoint_policy.h"

#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim/registry.h"

namespace ubsrl::trainer {
namespace {

absl::Status Prefixed(const char* prefix, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat(prefix, status.message()));
}

}  // namespace

algo::EnvDims EnvDimsOf(const sim::ScenarioSpec& spec) {
  return {.robots = spec.num_robots,
          .obs = spec.obs_dim,
          .state = spec.state_dim,
          .action = spec.action_dim};
}

absl::StatusOr<CheckpointPolicy> LoadCheckpointPolicy(const proto::Checkpoint& checkpoint) {
  const proto::TrainConfig& config = checkpoint.config();
  auto scenario = sim::MakeScenario(config.scenario(), {.num_robots = config.robots()});
  if (!scenario.ok()) return Prefixed("checkpoint config: ", scenario.status());
  auto algorithm =
      algo::MakeAlgorithm(config.algorithm(), EnvDimsOf((*scenario)->spec()), config.seed(),
                          /*tier_thread=*/false);  // acting only: no update rounds
  if (!algorithm.ok()) return algorithm.status();
  if (absl::Status s = (*algorithm)->Load(checkpoint.algorithm()); !s.ok()) {
    return Prefixed("checkpoint: ", s);
  }
  return CheckpointPolicy{.scenario = *std::move(scenario), .algorithm = *std::move(algorithm)};
}

}  // namespace ubsrl::trainer

// Running whole episodes with a hand-made policy (random or scripted), for the `ubsrl sim`
// tool, the benchmarks and tests. Learned policies come through the learning core instead.
#ifndef UBSRL_SIM_ROLLOUT_H_
#define UBSRL_SIM_ROLLOUT_H_

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "common/rng.h"
#include "sim/render.h"
#include "sim/scenario.h"

namespace ubsrl::sim {

enum class PolicyKind { kRandom, kScripted, kZero };
absl::StatusOr<PolicyKind> ParsePolicyKind(std::string_view name);

// Whatever chooses every robot's action each step: a hand-made policy here, a learned one
// in the tool's `eval`.
class ActionSource {
 public:
  virtual ~ActionSource() = default;
  virtual void BeginEpisode(uint64_t seed) = 0;
  // Fills num_robots * action_dim actions for the scenario's current state.
  virtual void Act(Scenario& scenario, std::span<float> actions) = 0;
  // Called after every Step(), with that step's rewards, costs and outcome readable.
  virtual void AfterStep(const Scenario& /*scenario*/) {}
};

// The random policy draws uniform [-1, 1] actions from its own generator, seeded per
// episode, so rollouts are reproducible.
class HandPolicy final : public ActionSource {
 public:
  explicit HandPolicy(PolicyKind kind) : kind_(kind) {}
  void BeginEpisode(uint64_t seed) override { rng_.Seed(seed ^ 0x5EED5EED5EED5EEDull); }
  void Act(Scenario& scenario, std::span<float> actions) override;

 private:
  PolicyKind kind_;
  Rng rng_;
};

struct EpisodeStats {
  uint64_t seed = 0;
  double episode_return = 0.0;  // summed over robots and steps
  double episode_cost = 0.0;    // summed over robots and steps
  int steps = 0;
  int unsafe_robot_steps = 0;  // robot-steps with cost 1
  Outcome outcome = Outcome::kRunning;
  // Scenarios with a formation: Scenario::formation_error() averaged over the steps taken.
  std::optional<FormationError> formation;
};

// Resets `scenario` with `seed` and steps it to the end. When `trace` is set, it records
// the episode for rendering. `actions` is scratch space of num_robots * action_dim floats.
EpisodeStats RunEpisode(Scenario& scenario, ActionSource& policy, uint64_t seed,
                        std::vector<float>& actions, EpisodeTrace* trace = nullptr);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_ROLLOUT_H_

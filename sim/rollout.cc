#include "sim/rollout.h"

#include <algorithm>

#include "absl/strings/str_format.h"

namespace ubsrl::sim {

absl::StatusOr<PolicyKind> ParsePolicyKind(std::string_view name) {
  if (name == "random") return PolicyKind::kRandom;
  if (name == "scripted") return PolicyKind::kScripted;
  if (name == "zero") return PolicyKind::kZero;
  return absl::InvalidArgumentError(
      absl::StrFormat("unknown policy '%s'; known: random, scripted, zero", name));
}

void HandPolicy::Act(Scenario& scenario, std::span<float> actions) {
  switch (kind_) {
    case PolicyKind::kRandom:
      for (float& a : actions) a = static_cast<float>(rng_.Uniform(-1.0, 1.0));
      break;
    case PolicyKind::kScripted:
      scenario.ScriptedActions(actions);
      break;
    case PolicyKind::kZero:
      std::fill(actions.begin(), actions.end(), 0.0f);
      break;
  }
}

EpisodeStats RunEpisode(Scenario& scenario, ActionSource& policy, uint64_t seed,
                        std::vector<float>& actions, EpisodeTrace* trace) {
  const ScenarioSpec& spec = scenario.spec();
  actions.resize(static_cast<size_t>(spec.num_robots) * spec.action_dim);
  EpisodeStats stats;
  stats.seed = seed;
  scenario.Reset(seed);
  policy.BeginEpisode(seed);
  if (trace != nullptr) trace->Begin(scenario, seed);
  while (!scenario.done()) {
    policy.Act(scenario, actions);
    scenario.Step(actions);
    policy.AfterStep(scenario);
    for (int i = 0; i < spec.num_robots; ++i) {
      stats.episode_return += scenario.rewards()[i];
      stats.episode_cost += scenario.costs()[i];
      if (scenario.costs()[i] > 0.0f) ++stats.unsafe_robot_steps;
    }
    if (trace != nullptr) trace->Record(scenario);
    if (const std::optional<FormationError> e = scenario.formation_error()) {
      if (!stats.formation) stats.formation.emplace();
      stats.formation->distance += e->distance;
      stats.formation->speed += e->speed;
      stats.formation->mean_speed += e->mean_speed;
    }
  }
  stats.steps = scenario.steps();
  if (stats.formation && stats.steps > 0) {
    stats.formation->distance /= stats.steps;
    stats.formation->speed /= stats.steps;
    stats.formation->mean_speed /= stats.steps;
  }
  stats.outcome = scenario.outcome();
  if (trace != nullptr) trace->End(scenario, stats.episode_return, stats.episode_cost);
  return stats;
}

}  // namespace ubsrl::sim

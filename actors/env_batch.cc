#include "actors/env_batch.h"

#include <algorithm>
#include <utility>

#include "common/check.h"
#include "common/seeds.h"
#include "common/status.h"
#include "sim/registry.h"

namespace ubsrl::actor {
namespace {

algo::EnvDims DimsOf(const sim::ScenarioSpec& spec) {
  return {.robots = spec.num_robots,
          .obs = spec.obs_dim,
          .state = spec.state_dim,
          .action = spec.action_dim};
}

// Env `env`'s n floats of an env-major buffer.
template <typename T>
std::span<T> Slice(std::vector<T>& v, int env, int n) {
  return std::span<T>(v).subspan(static_cast<size_t>(env) * n, n);
}

}  // namespace

absl::StatusOr<std::unique_ptr<EnvBatch>> EnvBatch::Create(const proto::TrainConfig& config,
                                                           int envs) {
  UBSRL_CHECK(envs >= 1, "at least one env");
  std::vector<Env> made(envs);
  for (Env& e : made) {
    UBSRL_ASSIGN_OR_RETURN(e.scenario,
                           sim::MakeScenario(config.scenario(), {.num_robots = config.robots()}));
  }
  return std::unique_ptr<EnvBatch>(new EnvBatch(std::move(made)));
}

EnvBatch::EnvBatch(std::vector<Env> envs)
    : envs_(std::move(envs)), layout_(DimsOf(envs_.front().scenario->spec())), d_(layout_.dims) {
  const size_t k = envs_.size();
  obs_.resize(k * d_.robots * d_.obs);
  state_.resize(k * d_.state);
  triggers_.resize(k * d_.robots);
  actions_.resize(k * d_.robots * d_.action);
  tiers_.resize(k * d_.robots, algo::Tier::kEvolution);
  rows_.resize(k * layout_.width);
  for (Env& e : envs_) {
    e.robot_costs.resize(d_.robots);
    e.end.mutable_robot_costs()->Reserve(d_.robots);
  }
}

void EnvBatch::Start(uint64_t run_seed, int actor_index) {
  run_seed_ = run_seed;
  actor_index_ = actor_index;
  next_episode_ = 0;
  for (int e = 0; e < size(); ++e) Reset(e);
}

void EnvBatch::Reset(int env) {
  Env& e = envs_[env];
  e.scenario->Reset(TrainEpisodeSeed(run_seed_, actor_index_, next_episode_++));
  std::fill(e.robot_costs.begin(), e.robot_costs.end(), 0.0);
  e.episode_return = e.episode_cost = 0.0;
  e.started = Clock::now();
  CopyCurrent(env);
}

void EnvBatch::CopyCurrent(int env) {
  const sim::Scenario& s = *envs_[env].scenario;
  std::ranges::copy(s.observations(), Slice(obs_, env, d_.robots * d_.obs).begin());
  std::ranges::copy(s.state(), Slice(state_, env, d_.state).begin());
  std::ranges::copy(s.triggers(), Slice(triggers_, env, d_.robots).begin());
}

void EnvBatch::Step(policy::Policy& policy, bool random, Rng& rng) {
  if (random) {
    for (float& a : actions_) a = static_cast<float>(rng.Uniform(-1.0, 1.0));
    const bool by_trigger = policy.has_recovery_tier();
    const double threshold = policy.trigger_threshold();
    for (size_t i = 0; i < tiers_.size(); ++i) {
      tiers_[i] =
          by_trigger && triggers_[i] >= threshold ? algo::Tier::kRecovery : algo::Tier::kEvolution;
    }
  } else {
    policy.Act(obs_, triggers_, /*explore=*/true, rng, actions_, tiers_);
  }
  for (int env = 0; env < size(); ++env) {
    Env& e = envs_[env];
    sim::Scenario& s = *e.scenario;
    const std::span<const float> actions = Slice(actions_, env, d_.robots * d_.action);
    s.Step(actions);
    const std::span<const float> rewards = s.rewards(), costs = s.costs();
    for (int i = 0; i < d_.robots; ++i) {
      e.episode_return += rewards[i];
      e.episode_cost += costs[i];
      e.robot_costs[i] += costs[i];
    }
    algo::PackTransition(layout_,
                         {.state = Slice(state_, env, d_.state),
                          .next_state = s.state(),
                          .obs = Slice(obs_, env, d_.robots * d_.obs),
                          .next_obs = s.observations(),
                          .actions = actions,
                          .rewards = rewards,
                          .costs = costs,
                          .triggers = Slice(triggers_, env, d_.robots),
                          .next_triggers = s.triggers(),
                          .done = s.terminal(),
                          .tiers = Slice(tiers_, env, d_.robots)},
                         Slice(rows_, env, layout_.width));
    e.ended = s.done();
    if (!e.ended) {
      CopyCurrent(env);
      continue;
    }
    FinishEpisode(env);
    Reset(env);
  }
}

void EnvBatch::FinishEpisode(int env) {
  Env& e = envs_[env];
  const sim::Scenario& s = *e.scenario;
  v1::EpisodeEnd& end = e.end;
  end.set_episode_return(e.episode_return);
  end.set_episode_cost(e.episode_cost);
  end.set_steps(s.steps());
  end.set_outcome(sim::OutcomeName(s.outcome()));
  // The learners' episode costs: a risk ending's cost repeats to the horizon
  // (common/algo/transition.h); episode_cost stays the cost as it was paid.
  algo::AbsorbingEpisodeCosts(e.robot_costs, s.costs(), s.risk_steps_left(), e.robot_costs);
  end.clear_robot_costs();
  for (double c : e.robot_costs) end.add_robot_costs(c);
  end.set_wall_seconds(std::chrono::duration<double>(Clock::now() - e.started).count());
}

std::span<const float> EnvBatch::row(int env) const {
  return std::span<const float>(rows_).subspan(static_cast<size_t>(env) * layout_.width,
                                               layout_.width);
}

const v1::EpisodeEnd* EnvBatch::episode_end(int env) const {
  return envs_[env].ended ? &envs_[env].end : nullptr;
}

}  // namespace ubsrl::actor

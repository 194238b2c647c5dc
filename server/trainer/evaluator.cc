#include "server/trainer/evaluator.h"

#include <algorithm>

#include "common/check.h"
#include "common/rng.h"
#include "common/seeds.h"

namespace ubsrl::trainer {

Evaluator::Evaluator(std::unique_ptr<sim::Scenario> scenario, int episodes, uint64_t run_seed,
                     double trigger_threshold)
    : scenario_(std::move(scenario)),
      episodes_(episodes),
      run_seed_(run_seed),
      recovery_(scenario_->spec().num_robots, trigger_threshold) {
  UBSRL_CHECK(episodes_ >= 1, "Evaluator needs at least one episode");
  const sim::ScenarioSpec& spec = scenario_->spec();
  obs_.resize(static_cast<size_t>(spec.num_robots) * spec.obs_dim);
  triggers_.resize(spec.num_robots);
  actions_.resize(static_cast<size_t>(spec.num_robots) * spec.action_dim);
  tiers_.resize(spec.num_robots);
}

EvalResult Evaluator::Run(policy::Policy& policy) {
  sim::Scenario& env = *scenario_;
  // Deterministic acting draws nothing, but Act() takes a generator: give it a fixed one.
  Rng rng(StreamSeed(run_seed_, SeedStream::kEvalEpisodes));
  recovery_.Clear();
  EvalResult r;
  r.episodes = episodes_;
  int counts[4] = {0, 0, 0, 0};
  double total_return = 0.0, total_cost = 0.0, total_steps = 0.0;
  for (int j = 0; j < episodes_; ++j) {
    env.Reset(EvalEpisodeSeed(run_seed_, j));
    recovery_.BeginEpisode(env.triggers());
    while (!env.done()) {
      // The scenario's spans change on Step(); Act() reads copies.
      std::ranges::copy(env.observations(), obs_.begin());
      std::ranges::copy(env.triggers(), triggers_.begin());
      policy.Act(obs_, triggers_, /*explore=*/false, rng, actions_, tiers_);
      env.Step(actions_);
      for (float x : env.rewards()) total_return += x;
      for (float x : env.costs()) total_cost += x;
      recovery_.Observe(env.triggers());
    }
    recovery_.EndEpisode();
    total_steps += env.steps();
    ++counts[static_cast<int>(env.outcome())];
  }
  const double n = episodes_;
  r.success_rate = counts[static_cast<int>(sim::Outcome::kSuccess)] / n;
  r.risk_rate = counts[static_cast<int>(sim::Outcome::kRisk)] / n;
  r.timeout_rate = counts[static_cast<int>(sim::Outcome::kTimeout)] / n;
  r.mean_return = total_return / n;
  r.mean_cost = total_cost / n;
  r.mean_steps = total_steps / n;
  r.recovery = recovery_.Summarize();
  return r;
}

}  // namespace ubsrl::trainer

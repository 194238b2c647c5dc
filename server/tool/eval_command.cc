// `ubsrl eval`: deterministic episodes (no exploration noise) of the policy checkpointed by a
// training run, with the same per-episode lines, summary and pictures as `ubsrl sim`, plus
// the share of robot-steps each tier acted.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "common/algo/algorithm.h"
#include "common/rng.h"
#include "server/tool/commands.h"
#include "server/tool/episode_report.h"
#include "server/tool/flags.h"
#include "server/trainer/run_dir.h"
#include "sim/registry.h"
#include "sim/rollout.h"

namespace ubsrl::tool {
namespace {

// A learned policy as an ActionSource: every robot acts with the tier its trigger selects.
class LearnedPolicy final : public sim::ActionSource {
 public:
  explicit LearnedPolicy(algo::Algorithm* algorithm)
      : algorithm_(algorithm), tiers_(algorithm->dims().robots) {}
  void BeginEpisode(uint64_t seed) override { rng_.Seed(seed); }
  void Act(sim::Scenario& scenario, std::span<float> actions) override {
    algorithm_->Act(scenario.observations(), scenario.triggers(), /*explore=*/false, rng_, actions,
                    tiers_);
    for (algo::Tier t : tiers_) (t == algo::Tier::kRecovery ? recovery_ : evolution_)++;
  }
  double recovery_share() const {
    const double total = static_cast<double>(recovery_ + evolution_);
    return total > 0 ? recovery_ / total : 0.0;
  }

 private:
  algo::Algorithm* algorithm_;
  std::vector<algo::Tier> tiers_;
  Rng rng_;
  int64_t recovery_ = 0, evolution_ = 0;
};

// Value bias of the reward critic: over deterministic episodes, Q_i^1(s_t, a_t) (divided by
// reward_scale) against the
// discounted return G_t = sum_k gamma^k r_{i,t+k} that followed. An episode cut at the
// horizon truncates G_t, so only steps with at least `tail` steps left before the horizon
// count (gamma^tail of the value is missing there at most: 0.99^200 = 13%).
void PrintCriticCalibration(sim::Scenario& scenario, algo::Algorithm& algorithm, uint64_t seed,
                            int episodes) {
  const algo::EnvDims& d = algorithm.dims();
  const double gamma = algorithm.config().gamma();
  const double scale = algorithm.config().reward_scale();  // Q is in units of scaled rewards
  const int max_steps = scenario.spec().max_steps, tail = std::min(200, max_steps / 2);
  std::vector<float> obs, triggers, actions(static_cast<size_t>(d.robots) * d.action);
  std::vector<algo::Tier> tiers(d.robots);
  std::vector<std::vector<double>> q(d.robots), r(d.robots);
  std::vector<double> q_sum(d.robots, 0), g_sum(d.robots, 0), abs_sum(d.robots, 0);
  std::vector<int64_t> count(d.robots, 0);
  Rng rng;
  for (int e = 0; e < episodes; ++e) {
    scenario.Reset(seed + e);
    for (auto& v : q) v.clear();
    for (auto& v : r) v.clear();
    while (!scenario.done()) {
      obs.assign(scenario.observations().begin(), scenario.observations().end());
      triggers.assign(scenario.triggers().begin(), scenario.triggers().end());
      algorithm.Act(obs, triggers, /*explore=*/false, rng, actions, tiers);
      for (int i = 0; i < d.robots; ++i) {
        q[i].push_back(algorithm.CriticValue(i, scenario.state(), actions) / scale);
      }
      scenario.Step(actions);
      for (int i = 0; i < d.robots; ++i) r[i].push_back(scenario.rewards()[i]);
    }
    // A risk or success end is terminal (G is exact); a horizon end truncates it.
    const bool truncated = scenario.steps() >= max_steps;
    for (int i = 0; i < d.robots; ++i) {
      double g = 0;
      for (int t = static_cast<int>(r[i].size()) - 1; t >= 0; --t) {
        g = r[i][t] + gamma * g;
        if (truncated && t > max_steps - tail) continue;
        q_sum[i] += q[i][t];
        g_sum[i] += g;
        abs_sum[i] += std::abs(q[i][t] - g);
        ++count[i];
      }
    }
  }
  std::printf("reward critic Q_i^1(s, a) against the discounted return that followed (gamma %g):\n",
              gamma);
  for (int i = 0; i < d.robots; ++i) {
    const double n = static_cast<double>(std::max<int64_t>(count[i], 1));
    std::printf("  robot %d: mean Q %.3f, mean return %.3f, bias %+.3f, mean |error| %.3f (%lld steps)\n",
                i, q_sum[i] / n, g_sum[i] / n, (q_sum[i] - g_sum[i]) / n, abs_sum[i] / n,
                static_cast<long long>(count[i]));
  }
}

}  // namespace

int EvalCommand(const std::vector<std::string>& args) {
  if (!args.empty()) {
    PrintError("'eval' takes flags only; unexpected argument '" + args.front() + "'");
    return kExitUsage;
  }
  const std::string run = absl::GetFlag(FLAGS_run);
  const int episodes = absl::GetFlag(FLAGS_episodes);
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  const std::string render = absl::GetFlag(FLAGS_render);
  const bool json = absl::GetFlag(FLAGS_json);
  if (run.empty()) {
    PrintError("--run DIR is required (a directory written by `ubsrl train`)");
    return kExitUsage;
  }
  if (episodes < 1 || episodes > 100000) {
    PrintError(absl::StrFormat("--episodes must be in [1, 100000]; got %d", episodes));
    return kExitUsage;
  }
  if (!render.empty() && !CanWriteFile(render)) {
    PrintError("--render: cannot write '" + render + "'");
    return kExitUsage;
  }
  auto checkpoint = trainer::ReadCheckpoint(trainer::RunDir(run).checkpoint());
  if (!checkpoint.ok()) {
    PrintError(std::string(checkpoint.status().message()));
    return kExitUsage;
  }
  const proto::TrainConfig& config = checkpoint->config();
  auto made = sim::MakeScenario(config.scenario(), {.num_robots = config.robots()});
  if (!made.ok()) {
    PrintError("checkpoint config: " + std::string(made.status().message()));
    return kExitUsage;
  }
  sim::Scenario& scenario = **made;
  const sim::ScenarioSpec& spec = scenario.spec();
  const algo::EnvDims dims{.robots = spec.num_robots,
                           .obs = spec.obs_dim,
                           .state = spec.state_dim,
                           .action = spec.action_dim};
  auto algorithm = algo::MakeAlgorithm(config.algorithm(), dims, config.seed());
  if (!algorithm.ok()) {
    PrintError(std::string(algorithm.status().message()));
    return kExitUsage;
  }
  if (absl::Status s = (*algorithm)->Load(checkpoint->algorithm()); !s.ok()) {
    PrintError("checkpoint: " + std::string(s.message()));
    return kExitUsage;
  }
  LearnedPolicy policy(algorithm->get());
  proto::SimSummary summary;
  summary.set_scenario(spec.name);
  summary.set_policy(config.algorithm().algo());
  summary.set_robots(spec.num_robots);
  summary.set_seed(seed);
  if (!json) {
    std::printf("%s on %s, %d robot(s), checkpoint at env step %lld, seeds %llu..%llu\n",
                config.algorithm().algo().c_str(), spec.name.c_str(), spec.num_robots,
                static_cast<long long>(checkpoint->env_steps()),
                static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed + episodes - 1));
  }
  const std::string title =
      absl::StrFormat("%s, %s after %lld env steps (deterministic)", spec.name,
                      config.algorithm().algo(), static_cast<long long>(checkpoint->env_steps()));
  const int code = RunAndReport(scenario, policy, seed, episodes, render, title, json, &summary);
  if (code == kExitOk && !json) {
    std::printf("recovery tier acted in %.1f%% of robot-steps\n", 100 * policy.recovery_share());
    if (absl::GetFlag(FLAGS_critic)) {
      PrintCriticCalibration(scenario, **algorithm, seed, episodes);
    }
  }
  return code;
}

}  // namespace ubsrl::tool

// `ubsrl sim`: episodes of one scenario under a hand-made policy, with per-episode lines, a
// summary and an optional SVG picture.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/str_format.h"
#include "server/tool/commands.h"
#include "server/tool/episode_report.h"
#include "server/tool/scenario_info.h"
#include "sim/registry.h"
#include "sim/rollout.h"

namespace ubsrl::tool {
namespace {

constexpr int kMaxEpisodes = 1000000;

struct SimOptions {
  std::string scenario;
  std::optional<int> robots;
  uint64_t seed = 1;
  int episodes = 10;
  std::string policy = "random";
  std::string render;
  bool json = false;
};

int RunSim(const SimOptions& o) {
  auto policy_kind = sim::ParsePolicyKind(o.policy);
  if (!policy_kind.ok()) {
    PrintError("--policy: " + std::string(policy_kind.status().message()));
    return kExitUsage;
  }
  auto made = sim::MakeScenario(o.scenario, {.num_robots = o.robots.value_or(0)});
  if (!made.ok()) {
    const bool robots_wrong =
        o.robots.has_value() &&
        std::ranges::find(sim::ScenarioNames(), o.scenario) != sim::ScenarioNames().end();
    PrintError(std::string(robots_wrong ? "--robots: " : "--scenario: ") +
               std::string(made.status().message()));
    return kExitUsage;
  }
  if (!o.render.empty() && !CanWriteFile(o.render)) {
    PrintError("--render: cannot write '" + o.render + "'");
    return kExitUsage;
  }
  sim::Scenario& scenario = **made;
  const sim::ScenarioSpec& spec = scenario.spec();
  sim::HandPolicy policy(*policy_kind);
  proto::SimSummary summary;
  summary.set_scenario(spec.name);
  summary.set_policy(o.policy);
  summary.set_robots(spec.num_robots);
  summary.set_seed(o.seed);

  if (!o.json) {
    std::printf("scenario %s, %d robot(s), policy %s, seeds %llu..%llu\n", spec.name.c_str(),
                spec.num_robots, summary.policy().c_str(), static_cast<unsigned long long>(o.seed),
                static_cast<unsigned long long>(o.seed + o.episodes - 1));
  }
  const std::string title =
      absl::StrFormat("%s, %d robot(s), policy %s", spec.name, spec.num_robots, summary.policy());
  if (absl::Status s =
          RunEpisodes(scenario, policy, o.seed, o.episodes, o.render, title, o.json, &summary);
      !s.ok()) {
    PrintError("--render: " + std::string(s.message()));
    return kExitFailure;
  }
  if (o.json) {
    PrintJson(summary);
  } else {
    PrintRunReport(summary, o.render);
  }
  return kExitOk;
}

}  // namespace

void AddSimCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* c = app.add_subcommand("sim", "run episodes of a scenario with a hand-made policy");
  c->add_option("--scenario", o->scenario, "scenario name (see `ubsrl scenarios`)")->required();
  c->add_option("--robots", o->robots,
                "robot count of a multi-robot scenario (default: the scenario's)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--seed", o->seed, "seed of the first episode (episode k uses seed + k)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--episodes", o->episodes, "number of episodes")
      ->check(CLI::Range(1, kMaxEpisodes));
  c->add_option("--policy", o->policy, "the hand-made policy")
      ->check(CLI::IsMember({"random", "scripted", "zero"}));
  c->add_option("--render", o->render, "draw the first episodes into this SVG file");
  c->add_flag("--json", o->json, "print the results as JSON instead of text");
  c->callback([o, exit_code] { *exit_code = RunSim(*o); });
}

}  // namespace ubsrl::tool

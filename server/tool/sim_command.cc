// `ubsrl sim`: episodes of one scenario under a hand-made policy, with per-episode lines, a
// summary and an optional SVG picture.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "server/tool/commands.h"
#include "server/tool/episode_report.h"
#include "server/tool/flags.h"
#include "server/tool/scenario_info.h"
#include "sim/registry.h"
#include "sim/rollout.h"

namespace ubsrl::tool {
namespace {

constexpr int kMaxEpisodes = 1000000;

}  // namespace

int SimCommand(const std::vector<std::string>& args) {
  if (!args.empty()) {
    PrintError("'sim' takes flags only; unexpected argument '" + args.front() + "'");
    return kExitUsage;
  }
  const std::string name = absl::GetFlag(FLAGS_scenario);
  const int robots = absl::GetFlag(FLAGS_robots);
  const int episodes = absl::GetFlag(FLAGS_episodes);
  const uint64_t seed = absl::GetFlag(FLAGS_seed);
  const std::string render = absl::GetFlag(FLAGS_render);
  const bool json = absl::GetFlag(FLAGS_json);
  if (name.empty()) {
    PrintError("--scenario is required (see `ubsrl scenarios`)");
    return kExitUsage;
  }
  if (robots < 0) {
    PrintError(absl::StrFormat("--robots must be >= 0 (0 = default); got %d", robots));
    return kExitUsage;
  }
  if (episodes < 1 || episodes > kMaxEpisodes) {
    PrintError(absl::StrFormat("--episodes must be in [1, %d]; got %d", kMaxEpisodes, episodes));
    return kExitUsage;
  }
  auto policy_kind = sim::ParsePolicyKind(absl::GetFlag(FLAGS_policy));
  if (!policy_kind.ok()) {
    PrintError("--policy: " + std::string(policy_kind.status().message()));
    return kExitUsage;
  }
  auto made = sim::MakeScenario(name, {.num_robots = robots});
  if (!made.ok()) {
    PrintError(std::string(made.status().message()));
    return kExitUsage;
  }
  if (!render.empty() && !CanWriteFile(render)) {
    PrintError("--render: cannot write '" + render + "'");
    return kExitUsage;
  }
  sim::Scenario& scenario = **made;
  const sim::ScenarioSpec& spec = scenario.spec();
  sim::HandPolicy policy(*policy_kind);
  proto::SimSummary summary;
  summary.set_scenario(spec.name);
  summary.set_policy(absl::GetFlag(FLAGS_policy));
  summary.set_robots(spec.num_robots);
  summary.set_seed(seed);

  if (!json) {
    std::printf("scenario %s, %d robot(s), policy %s, seeds %llu..%llu\n", spec.name.c_str(),
                spec.num_robots, summary.policy().c_str(), static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed + episodes - 1));
  }
  const std::string title =
      absl::StrFormat("%s, %d robot(s), policy %s", spec.name, spec.num_robots, summary.policy());
  return RunAndReport(scenario, policy, seed, episodes, render, title, json, &summary);
}

}  // namespace ubsrl::tool

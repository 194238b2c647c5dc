// `ubsrl sim`: episodes of one scenario under a hand-made policy, with per-episode lines, a
// summary and an optional SVG picture.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/util/json_util.h"
#include "server/tool/commands.h"
#include "server/tool/flags.h"
#include "server/tool/scenario_info.h"
#include "sim/registry.h"
#include "sim/render.h"
#include "sim/rollout.h"

namespace ubsrl::tool {
namespace {

constexpr int kMaxEpisodes = 1000000;
constexpr int kMaxRenderedEpisodes = 6;

// Fails early, before any episode runs, when the picture could not be written.
bool CanWrite(const std::string& path) {
  const std::string probe = path + ".tmp";
  std::ofstream f(probe, std::ios::binary | std::ios::trunc);
  if (!f) return false;
  f.close();
  std::remove(probe.c_str());
  return true;
}

struct MeanStd {
  double mean = 0.0, std = 0.0;
};
MeanStd Moments(const std::vector<double>& v) {
  MeanStd m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.std += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(m.std / static_cast<double>(v.size()));
  return m;
}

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
  if (!render.empty() && !CanWrite(render)) {
    PrintError("--render: cannot write '" + render + "'");
    return kExitUsage;
  }
  sim::Scenario& scenario = **made;
  const sim::ScenarioSpec& spec = scenario.spec();
  sim::HandPolicy policy(*policy_kind);
  std::vector<float> actions;
  std::vector<sim::EpisodeTrace> traces;
  proto::SimSummary summary;
  summary.set_scenario(spec.name);
  summary.set_policy(absl::GetFlag(FLAGS_policy));
  summary.set_robots(spec.num_robots);
  summary.set_seed(seed);
  summary.set_episodes(episodes);

  if (!json) {
    std::printf("scenario %s, %d robot(s), policy %s, seeds %llu..%llu\n", spec.name.c_str(),
                spec.num_robots, summary.policy().c_str(), static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed + episodes - 1));
    std::printf("%8s %12s %10s %8s %6s  %s\n", "episode", "seed", "return", "cost", "steps",
                "outcome");
  }
  std::vector<double> returns, costs;
  int64_t total_steps = 0;
  int counts[4] = {0, 0, 0, 0};
  const auto start = std::chrono::steady_clock::now();
  for (int e = 0; e < episodes; ++e) {
    sim::EpisodeTrace* trace = nullptr;
    if (!render.empty() && e < kMaxRenderedEpisodes) trace = &traces.emplace_back();
    const sim::EpisodeStats st = sim::RunEpisode(scenario, policy, seed + e, actions, trace);
    returns.push_back(st.episode_return);
    costs.push_back(st.episode_cost);
    total_steps += st.steps;
    ++counts[static_cast<int>(st.outcome)];
    *summary.add_results() = ToProto(st, e + 1, spec.num_robots);
    if (!json) {
      std::printf("%8d %12llu %10.3f %8.1f %6d  %s\n", e + 1,
                  static_cast<unsigned long long>(st.seed), st.episode_return, st.episode_cost,
                  st.steps, sim::OutcomeName(st.outcome));
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const MeanStd r = Moments(returns), c = Moments(costs);
  summary.set_mean_return(r.mean);
  summary.set_std_return(r.std);
  summary.set_mean_cost(c.mean);
  summary.set_std_cost(c.std);
  summary.set_success_rate(counts[static_cast<int>(sim::Outcome::kSuccess)] / double(episodes));
  summary.set_risk_rate(counts[static_cast<int>(sim::Outcome::kRisk)] / double(episodes));
  summary.set_timeout_rate(counts[static_cast<int>(sim::Outcome::kTimeout)] / double(episodes));
  summary.set_mean_steps(static_cast<double>(total_steps) / episodes);
  summary.set_env_steps_per_second(seconds > 0 ? total_steps / seconds : 0.0);

  if (!render.empty()) {
    const std::string title = absl::StrFormat("%s, %d robot(s), policy %s", spec.name,
                                              spec.num_robots, summary.policy());
    absl::Status s = sim::WriteSvg(render, title, traces, kMaxRenderedEpisodes);
    if (!s.ok()) {
      PrintError(std::string(s.message()));
      return kExitFailure;
    }
  }
  if (json) {
    std::string out;
    google::protobuf::util::JsonPrintOptions options;
    options.add_whitespace = true;
    options.always_print_primitive_fields = true;
    (void)google::protobuf::util::MessageToJsonString(summary, &out, options);
    std::printf("%s", out.c_str());
    return kExitOk;
  }
  std::printf(
      "summary: return %.3f +- %.3f, cost %.2f +- %.2f (summed over robots), success %.0f%%, "
      "risk %.0f%%, timeout %.0f%%, %.0f env steps/s\n",
      r.mean, r.std, c.mean, c.std, 100 * summary.success_rate(), 100 * summary.risk_rate(),
      100 * summary.timeout_rate(), summary.env_steps_per_second());
  if (!render.empty()) {
    std::printf("rendered %d of %d episode(s) to %s\n", static_cast<int>(traces.size()), episodes,
                render.c_str());
  }
  return kExitOk;
}

}  // namespace ubsrl::tool

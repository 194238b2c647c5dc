#include "server/tool/episode_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "google/protobuf/util/json_util.h"
#include "server/tool/commands.h"
#include "server/tool/scenario_info.h"
#include "sim/render.h"

namespace ubsrl::tool {

bool CanWriteFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) return false;
  const std::string probe = path + ".probe";
  std::ofstream f(probe, std::ios::binary | std::ios::trunc);
  if (!f) return false;
  f.close();
  std::remove(probe.c_str());
  return true;
}

void AddEpisode(const sim::EpisodeStats& stats, int num_robots, bool quiet,
                proto::SimSummary* summary) {
  const int episode = summary->results_size() + 1;
  *summary->add_results() = ToProto(stats, episode, num_robots);
  if (!quiet) {
    std::printf("%8d %12llu %10.3f %8.1f %6d  %s\n", episode,
                static_cast<unsigned long long>(stats.seed), stats.episode_return,
                stats.episode_cost, stats.steps, sim::OutcomeName(stats.outcome));
  }
}

void FinishSummary(double seconds, proto::SimSummary* summary) {
  const int n = summary->results_size();
  if (n == 0) return;
  double ret = 0, cost = 0, steps = 0, success = 0, risk = 0, timeout = 0;
  for (const proto::EpisodeResult& r : summary->results()) {
    ret += r.episode_return();
    cost += r.episode_cost();
    steps += r.steps();
    success += r.outcome() == "success";
    risk += r.outcome() == "risk";
    timeout += r.outcome() == "timeout";
  }
  const double mr = ret / n, mc = cost / n;
  double vr = 0, vc = 0;
  for (const proto::EpisodeResult& r : summary->results()) {
    vr += (r.episode_return() - mr) * (r.episode_return() - mr);
    vc += (r.episode_cost() - mc) * (r.episode_cost() - mc);
  }
  summary->set_episodes(n);
  summary->set_mean_return(mr);
  summary->set_std_return(std::sqrt(vr / n));
  summary->set_mean_cost(mc);
  summary->set_std_cost(std::sqrt(vc / n));
  summary->set_success_rate(success / n);
  summary->set_risk_rate(risk / n);
  summary->set_timeout_rate(timeout / n);
  summary->set_mean_steps(steps / n);
  summary->set_env_steps_per_second(seconds > 0 ? steps / seconds : 0.0);
  if (summary->results(0).has_formation()) {
    proto::FormationErrors* f = summary->mutable_formation();
    f->Clear();
    for (const proto::EpisodeResult& r : summary->results()) {
      f->set_distance_error(f->distance_error() + r.formation().distance_error() / n);
      f->set_speed_error(f->speed_error() + r.formation().speed_error() / n);
      f->set_speed(f->speed() + r.formation().speed() / n);
    }
  }
}

double MeanSuccessSteps(const proto::SimSummary& summary) {
  double steps = 0;
  int successes = 0;
  for (const proto::EpisodeResult& r : summary.results()) {
    if (r.outcome() != "success") continue;
    steps += r.steps();
    ++successes;
  }
  return successes > 0 ? steps / successes : std::numeric_limits<double>::quiet_NaN();
}

void PrintEpisodeHeader() {
  std::printf("%8s %12s %10s %8s %6s  %s\n", "episode", "seed", "return", "cost", "steps",
              "outcome");
}

void PrintSummary(const proto::SimSummary& s) {
  std::printf(
      "summary: return %.3f +- %.3f, cost %.2f +- %.2f (summed over robots), success %.0f%%, "
      "risk %.0f%%, timeout %.0f%%, %.0f env steps/s\n",
      s.mean_return(), s.std_return(), s.mean_cost(), s.std_cost(), 100 * s.success_rate(),
      100 * s.risk_rate(), 100 * s.timeout_rate(), s.env_steps_per_second());
  if (s.has_formation()) {
    std::printf(
        "formation (paper Fig. 12): distance error %.3f m (against the preset distances), speed "
        "error %.3f m/s (against the robots' mean speed, %.3f m/s)\n",
        s.formation().distance_error(), s.formation().speed_error(), s.formation().speed());
  }
}

void PrintJson(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  std::printf("%s", out.c_str());
}

absl::Status RunEpisodes(sim::Scenario& scenario, sim::ActionSource& policy, uint64_t seed,
                         int episodes, const std::string& render, const std::string& title,
                         bool quiet, proto::SimSummary* summary) {
  const int robots = scenario.spec().num_robots;
  if (!quiet) PrintEpisodeHeader();
  std::vector<float> actions;
  std::vector<sim::EpisodeTrace> traces;
  const auto start = std::chrono::steady_clock::now();
  for (int e = 0; e < episodes; ++e) {
    sim::EpisodeTrace* trace = nullptr;
    if (!render.empty() && e < kMaxRenderedEpisodes) trace = &traces.emplace_back();
    AddEpisode(sim::RunEpisode(scenario, policy, seed + e, actions, trace), robots, quiet, summary);
  }
  FinishSummary(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                summary);
  if (render.empty()) return absl::OkStatus();
  return sim::WriteSvg(render, title, traces, kMaxRenderedEpisodes);
}

void PrintRunReport(const proto::SimSummary& summary, const std::string& render) {
  PrintSummary(summary);
  if (!render.empty()) {
    std::printf("rendered %d of %d episode(s) to %s\n",
                std::min(summary.episodes(), kMaxRenderedEpisodes), summary.episodes(),
                render.c_str());
  }
}

}  // namespace ubsrl::tool

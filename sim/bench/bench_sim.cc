// ubsrl-bench-sim: env steps per second of every scenario, single-threaded (median of
// several runs), and with one env per process in N processes at once (aggregate).
// Actions are uniform random; episodes reset as they end (reset time is included).
//
//   ubsrl-bench-sim [--scenarios a,b] [--steps N] [--runs R] [--processes P] [--json]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/malloc_tuning.h"
#include "common/rng.h"
#include "sim/registry.h"

ABSL_FLAG(std::string, scenarios, "", "comma-separated scenarios (default: all)");
ABSL_FLAG(int, steps, 100000, "env steps per timed run");
ABSL_FLAG(int, runs, 5, "timed runs per scenario (the median is reported)");
ABSL_FLAG(int, processes, 2, "processes for the parallel figure (0 = skip)");
ABSL_FLAG(bool, json, false, "print JSON");

namespace ubsrl::sim {
namespace {

// Steps one env for `steps` steps; returns steps per second.
double TimedRun(Scenario& s, int steps, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> a(s.spec().num_robots * s.spec().action_dim);
  uint64_t episode = seed * 1000;
  s.Reset(episode);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) {
    if (s.done()) s.Reset(++episode);
    for (float& x : a) x = static_cast<float>(rng.Uniform(-1.0, 1.0));
    s.Step(a);
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return steps / sec;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Runs `processes` forked children, each timing `steps` steps of its own env; returns the
// aggregate steps/s (total steps / slowest child's wall time).
double ParallelRun(const std::string& name, int processes, int steps) {
  int pipes[2];
  if (pipe(pipes) != 0) return 0.0;
  std::vector<pid_t> children;
  for (int p = 0; p < processes; ++p) {
    const pid_t pid = fork();
    if (pid == 0) {
      close(pipes[0]);
      auto s = MakeScenario(name);
      const double rate = s.ok() ? TimedRun(**s, steps, 100 + p) : 0.0;
      const double seconds = rate > 0 ? steps / rate : 0.0;
      (void)!write(pipes[1], &seconds, sizeof(seconds));
      _exit(0);
    }
    children.push_back(pid);
  }
  close(pipes[1]);
  double slowest = 0.0;
  for (int p = 0; p < processes; ++p) {
    double seconds = 0.0;
    if (read(pipes[0], &seconds, sizeof(seconds)) == sizeof(seconds)) {
      slowest = std::max(slowest, seconds);
    }
  }
  close(pipes[0]);
  for (pid_t pid : children) waitpid(pid, nullptr, 0);
  return slowest > 0 ? processes * steps / slowest : 0.0;
}

}  // namespace
}  // namespace ubsrl::sim

int main(int argc, char** argv) {
  ubsrl::TuneMallocForThroughput();
  absl::SetProgramUsageMessage(
      "ubsrl-bench-sim [--scenarios a,b] [--steps N] [--runs R] [--processes P] [--json]");
  absl::ParseCommandLine(argc, argv);
  std::vector<std::string> names = ubsrl::sim::ScenarioNames();
  if (!absl::GetFlag(FLAGS_scenarios).empty()) {
    names = absl::StrSplit(absl::GetFlag(FLAGS_scenarios), ',');
  }
  const int steps = absl::GetFlag(FLAGS_steps), runs = absl::GetFlag(FLAGS_runs);
  const int processes = absl::GetFlag(FLAGS_processes);
  if (steps < 1 || runs < 1 || processes < 0) {
    std::fprintf(stderr, "ubsrl-bench-sim: --steps and --runs must be >= 1, --processes >= 0\n");
    return 2;
  }
  const bool json = absl::GetFlag(FLAGS_json);
  if (!json) {
    std::printf("%-17s %6s %14s %14s %8s\n", "scenario", "robots", "1 core steps/s",
                absl::StrFormat("%d procs", processes).c_str(), "speedup");
  } else {
    std::printf("{\"steps_per_run\": %d, \"runs\": %d, \"processes\": %d, \"scenarios\": [\n",
                steps, runs, processes);
  }
  bool first = true;
  for (const std::string& name : names) {
    auto s = ubsrl::sim::MakeScenario(name);
    if (!s.ok()) {
      std::fprintf(stderr, "ubsrl-bench-sim: %s\n", std::string(s.status().message()).c_str());
      return 2;
    }
    ubsrl::sim::TimedRun(**s, std::min(steps, 5000), 1);  // warm-up
    std::vector<double> rates;
    for (int r = 0; r < runs; ++r) rates.push_back(ubsrl::sim::TimedRun(**s, steps, 2 + r));
    const double single = ubsrl::sim::Median(rates);
    const double parallel = processes > 0 ? ubsrl::sim::ParallelRun(name, processes, steps) : 0.0;
    if (json) {
      std::printf(
          "%s  {\"scenario\": \"%s\", \"robots\": %d, \"steps_per_second\": %.0f, "
          "\"parallel_steps_per_second\": %.0f, \"speedup\": %.3f}",
          first ? "" : ",\n", name.c_str(), (*s)->spec().num_robots, single, parallel,
          parallel / single);
    } else {
      std::printf("%-17s %6d %14.0f %14.0f %7.2fx\n", name.c_str(), (*s)->spec().num_robots, single,
                  parallel, parallel / single);
    }
    std::fflush(stdout);
    first = false;
  }
  if (json) std::printf("\n]}\n");
  return 0;
}

// ubsrl-bench-actors: total env steps/s of 1 and 2 real `ubsrl-actor` processes (build/bin)
// feeding one `ubsrl-learner` that only ingests (bench/learner_process.h IngestOnlyConfig:
// no update round, no evaluation), so the figure is the actors' stepping, batching and
// streaming. Each run starts a fresh learner and its actors (--envs each), waits until the
// learner's warm-up of start_steps uniform-random steps is over (the actors then act with the
// policy's batched forward pass) plus --warmup seconds, and takes the learner's
// transitions_stored over --seconds. CPU is cores used meanwhile (utime + stime of
// /proc/PID/stat per second) by the learner and by each actor. Runs alternate between the
// actor counts, --reps times; the figure is the median of each and their ratio, set against
// the ceiling the machine's cores allow when every process is CPU-bound:
//   ceiling(n) / rate(1) = min(n, cores / (actor CPU + learner CPU of the 1-actor run)).
//
//   ubsrl-bench-actors [--scenario S] [--envs K] [--seconds T] [--warmup W] [--reps R]
//                      [--actors 1,2] [--json]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/child_process.h"
#include "common/process_setup.h"
#include "server/learner/bench/bench_support.h"
#include "server/learner/bench/learner_process.h"

ABSL_FLAG(std::string, scenario, "formation_circle", "the scenario the actors step");
ABSL_FLAG(int, envs, 16, "environments per actor (ubsrl-actor --envs)");
ABSL_FLAG(double, seconds, 10, "measured seconds per run");
ABSL_FLAG(double, warmup, 2, "seconds after the learner's start_steps before measuring");
ABSL_FLAG(int, reps, 3, "runs of each actor count");
ABSL_FLAG(std::vector<std::string>, actors, std::vector<std::string>({"1", "2"}),
          "actor counts (comma-separated); the ratio is the largest over the smallest");
ABSL_FLAG(bool, json, false, "print JSON");

namespace ubsrl::learner::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::seconds kReadyTimeout{120}, kStopTimeout{20};

struct Run {
  int actors = 0, rep = 0;
  double steps_per_second = 0, learner_cores = 0;
  std::vector<double> actor_cores;
  double actors_cores() const {
    double sum = 0;
    for (double c : actor_cores) sum += c;
    return sum;
  }
};

absl::StatusOr<int64_t> StoredSteps(LearnerProcess& learner, int* connected) {
  absl::StatusOr<v1::LearnerStatus> s = learner.Status();
  if (!s.ok()) return s.status();
  *connected = 0;
  for (const v1::ActorStatus& a : s->actors()) *connected += a.connected() ? 1 : 0;
  return s->ingest().transitions_stored();
}

absl::StatusOr<Run> MeasureOnce(int actors, int rep) {
  const std::string scenario = absl::GetFlag(FLAGS_scenario);
  absl::StatusOr<std::unique_ptr<TempDir>> dir = TempDir::Create("ubsrl_bench_actors");
  if (!dir.ok()) return dir.status();
  absl::StatusOr<std::unique_ptr<LearnerProcess>> started =
      LearnerProcess::Start(scenario, (*dir)->path());
  if (!started.ok()) return started.status();
  LearnerProcess& learner = **started;
  std::vector<Child> children;
  for (int i = 0; i < actors; ++i) {
    absl::StatusOr<Child> child = Child::Spawn(
        {ExecutableDir() + "/ubsrl-actor", "--learner", learner.address(), "--envs",
         absl::StrCat(absl::GetFlag(FLAGS_envs)), "--id", absl::StrFormat("bench-actor-%d", i)},
        (*dir)->File(absl::StrFormat("actor-%d.log", i)));
    if (!child.ok()) return child.status();
    children.push_back(*std::move(child));
  }
  const auto failed = [&]() -> absl::Status {
    for (Child& c : children) {
      if (std::optional<int> code = c.process.Poll()) {
        return absl::InternalError(
            absl::StrFormat("ubsrl-actor exited with %d: %s", *code, c.LogTail()));
      }
    }
    if (std::optional<int> code = learner.child().process.Poll()) {
      return absl::InternalError(
          absl::StrFormat("ubsrl-learner exited with %d: %s", *code, learner.child().LogTail()));
    }
    return absl::OkStatus();
  };
  // Ready: every actor connected and the learner's warm-up over.
  const int64_t start_steps = IngestOnlyConfig(scenario).start_steps();
  const Clock::time_point deadline = Clock::now() + kReadyTimeout;
  while (true) {
    if (absl::Status s = failed(); !s.ok()) return s;
    int connected = 0;
    absl::StatusOr<int64_t> steps = StoredSteps(learner, &connected);
    if (!steps.ok()) return steps.status();
    if (connected == actors && *steps >= start_steps) break;
    if (Clock::now() > deadline) return absl::DeadlineExceededError("the actors did not start");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_warmup)));

  const auto cpu = [&] {
    std::vector<double> c = {CpuSeconds(learner.pid()).value_or(0)};
    for (const Child& a : children) {
      c.push_back(CpuSeconds(a.process.pid()).value_or(0));
    }
    return c;
  };
  int connected = 0;
  const Clock::time_point t0 = Clock::now();
  const std::vector<double> cpu0 = cpu();
  absl::StatusOr<int64_t> n0 = StoredSteps(learner, &connected);
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_seconds)));
  absl::StatusOr<int64_t> n1 = StoredSteps(learner, &connected);
  const std::vector<double> cpu1 = cpu();
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!n0.ok()) return n0.status();
  if (!n1.ok()) return n1.status();
  if (absl::Status s = failed(); !s.ok()) return s;

  Run run{.actors = actors,
          .rep = rep,
          .steps_per_second = (*n1 - *n0) / dt,
          .learner_cores = (cpu1[0] - cpu0[0]) / dt};
  for (int i = 1; i <= actors; ++i) run.actor_cores.push_back((cpu1[i] - cpu0[i]) / dt);
  const std::vector<int> codes = StopAll(children, kStopTimeout);
  for (int i = 0; i < actors; ++i) {
    if (codes[i] != 0) {
      return absl::InternalError(
          absl::StrFormat("ubsrl-actor %d exited with %d: %s", i, codes[i], children[i].LogTail()));
    }
  }
  if (const int code = learner.Stop(); code != 0) {
    return absl::InternalError(
        absl::StrFormat("ubsrl-learner exited with %d: %s", code, learner.child().LogTail()));
  }
  return run;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

int Main() {
  std::vector<int> counts;
  for (const std::string& a : absl::GetFlag(FLAGS_actors)) {
    int n = 0;
    if (!absl::SimpleAtoi(a, &n) || n < 1) {
      absl::FPrintF(stderr, "ubsrl-bench-actors: --actors takes counts >= 1, not '%s'\n",
                    a.c_str());
      return 2;
    }
    counts.push_back(n);
  }
  std::sort(counts.begin(), counts.end());
  const bool json = absl::GetFlag(FLAGS_json);
  const int cores = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  if (!json) {
    absl::PrintF("%s\n%s, %d env(s) per actor, %.1f s per run\n", CpuModel().c_str(),
                 absl::GetFlag(FLAGS_scenario).c_str(), absl::GetFlag(FLAGS_envs),
                 absl::GetFlag(FLAGS_seconds));
    absl::PrintF("%6s %4s %12s %12s %s\n", "actors", "rep", "env steps/s", "learner CPU",
                 "actor CPU (each)");
  }
  std::vector<Run> runs;
  for (int rep = 1; rep <= absl::GetFlag(FLAGS_reps); ++rep) {
    for (int n : counts) {
      absl::StatusOr<Run> run = MeasureOnce(n, rep);
      if (!run.ok()) {
        absl::FPrintF(stderr, "ubsrl-bench-actors: %s\n", run.status().ToString().c_str());
        return 1;
      }
      if (!json) {
        std::vector<std::string> each;
        for (double c : run->actor_cores) each.push_back(absl::StrFormat("%.2f", c));
        absl::PrintF("%6d %4d %12.0f %12.2f %s\n", n, rep, run->steps_per_second,
                     run->learner_cores, absl::StrJoin(each, " ").c_str());
        std::fflush(stdout);
      }
      runs.push_back(*std::move(run));
    }
  }
  // Medians per count; the ratio and the CPU ceiling against the smallest count.
  std::vector<std::string> rows;
  double base = 0, base_cpu = 0;
  for (int n : counts) {
    std::vector<double> rates, learner, actor;
    for (const Run& r : runs) {
      if (r.actors != n) continue;
      rates.push_back(r.steps_per_second);
      learner.push_back(r.learner_cores);
      actor.push_back(r.actors_cores());
    }
    const double rate = Median(rates);
    if (n == counts.front()) {
      base = rate / n;
      base_cpu = (Median(actor) + Median(learner)) / n;  // cores per actor's worth of steps
    }
    const double ratio = rate / base, ceiling = std::min<double>(n, cores / base_cpu);
    if (json) {
      rows.push_back(
          absl::StrFormat("{\"actors\": %d, \"steps_per_second\": %.0f, \"learner_cores\": %.3f, "
                          "\"actors_cores\": %.3f, \"ratio\": %.3f, \"cpu_ceiling_ratio\": %.3f}",
                          n, rate, Median(learner), Median(actor), ratio, ceiling));
    } else {
      absl::PrintF(
          "median of %d actor(s): %.0f env steps/s (%.2fx one actor), learner CPU %.2f, "
          "actors CPU %.2f; ceiling on %d cores %.2fx\n",
          n, rate, ratio, Median(learner), Median(actor), cores, ceiling);
    }
  }
  if (json) {
    absl::PrintF(
        "{\"cpu\": \"%s\", \"scenario\": \"%s\", \"envs\": %d, \"seconds\": %.1f, "
        "\"cores\": %d,\n \"medians\": [%s]}\n",
        CpuModel().c_str(), absl::GetFlag(FLAGS_scenario).c_str(), absl::GetFlag(FLAGS_envs),
        absl::GetFlag(FLAGS_seconds), cores, absl::StrJoin(rows, ",\n  ").c_str());
  }
  return 0;
}

}  // namespace
}  // namespace ubsrl::learner::bench

int main(int argc, char** argv) {
  ubsrl::SetUpProcess();
  absl::SetProgramUsageMessage(
      "ubsrl-bench-actors [--scenario S] [--envs K] [--seconds T] [--reps R] [--json]");
  absl::ParseCommandLine(argc, argv);
  if (absl::GetFlag(FLAGS_envs) < 1 || absl::GetFlag(FLAGS_reps) < 1 ||
      !(absl::GetFlag(FLAGS_seconds) > 0) || absl::GetFlag(FLAGS_warmup) < 0) {
    absl::FPrintF(
        stderr,
        "ubsrl-bench-actors: --envs and --reps must be >= 1, --seconds > 0, --warmup >= 0\n");
    return 2;
  }
  return ubsrl::learner::bench::Main();
}

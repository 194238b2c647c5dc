// `ubsrl compare`: the paper's comparison tables (Tables 2-3: success, failure, risk and
// timeout rates, with return, cost and the recovery and time figures beside them) from one
// resumable command. It plans every (scenario, algorithm, seed) run (compare_plan.h), trains
// them in this process through trainer::LocalTrainer (the code path of `ubsrl train --local`),
// one at a time or, with --jobs N, N at a time on N threads (in plan order; a run's result
// does not depend on what trains beside it, only its wall time does), evaluates each finished
// run's final policy on held-out episodes (the code of `ubsrl eval`, heldout_eval.h) and the
// scripted policy once per scenario on the same episodes, and after every run rewrites
// OUT/results.csv and OUT/results.md (compare_table.h) and the evaluation curves. A rerun
// continues where the last one stopped: done runs and present held-out evaluations are not
// redone. Exit codes as in commands.h: 2 for bad input (before anything runs), 1 for a failure
// while running (the runs training beside it stop at a checkpoint), 3 when SIGINT or SIGTERM
// stopped it (the runs in training checkpointed first), 0 when every run is done.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "absl/cleanup/cleanup.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "common/algo/config_validation.h"
#include "common/io/atomic_file.h"
#include "common/status.h"
#include "common/stop_signal.h"
#include "server/tool/commands.h"
#include "server/tool/compare_plan.h"
#include "server/tool/compare_table.h"
#include "server/tool/config_flags.h"
#include "server/tool/curve_plot.h"
#include "server/tool/episode_report.h"
#include "server/tool/heldout_eval.h"
#include "server/trainer/local_trainer.h"
#include "server/trainer/progress.h"

namespace ubsrl::tool {
namespace {

// After the state of a new run whose folder holds files but no checkpoint.
constexpr const char* kClearedNote = ", its folder cleared first (it has no checkpoint)";

std::string HeldoutPath(const PlannedRun& run) { return run.dir + "/heldout.json"; }
// "circle td3 seed 1": how every line names a run.
std::string RunName(const PlannedRun& run) {
  return absl::StrFormat("%s %s seed %d", run.scenario, run.algo, run.seed);
}
std::string ScriptedPath(const CompareOptions& o, const std::string& scenario) {
  return absl::StrCat(o.out, "/scripted/", scenario, ".json");
}

// The held-out result stored at `path` if it is of `episodes` episodes from `seed` (and of a
// checkpoint at `env_steps`, unless that is negative); nullopt when missing or otherwise.
std::optional<HeldoutResult> StoredHeldout(const std::string& path, int episodes, uint64_t seed,
                                           int64_t env_steps) {
  absl::StatusOr<std::string> text = io::ReadFile(path);
  if (!text.ok()) return std::nullopt;
  absl::StatusOr<HeldoutResult> r = ParseHeldoutJson(*text);
  if (!r.ok() || r->summary.episodes() != episodes || r->summary.seed() != seed) {
    return std::nullopt;
  }
  if (env_steps >= 0 && r->checkpoint_env_steps != env_steps) return std::nullopt;
  return *std::move(r);
}

HeldoutFigures Figures(const HeldoutResult& r) {
  HeldoutFigures f;
  const proto::SimSummary& s = r.summary;
  f.success_rate = s.success_rate();
  f.risk_rate = s.risk_rate();
  f.timeout_rate = s.timeout_rate();
  f.mean_return = s.mean_return();
  f.mean_cost = s.mean_cost();
  f.success_steps = r.mean_success_steps;
  if (s.has_formation()) {
    f.formation_distance = s.formation().distance_error();
    f.formation_speed = s.formation().speed_error();
  }
  if (r.has_recovery_tier) {
    f.recovery_mean = r.recovery.mean;
    f.recovery_p95 = r.recovery.p95;
  }
  return f;
}

std::string Percent(double share) { return absl::StrFormat("%.0f%%", 100 * share); }

std::string DescribeHeldout(const HeldoutResult& r) {
  const proto::SimSummary& s = r.summary;
  return absl::StrFormat("success %s, risk %s, timeout %s, return %.3f, cost %.2f",
                         Percent(s.success_rate()), Percent(s.risk_rate()),
                         Percent(s.timeout_rate()), s.mean_return(), s.mean_cost());
}

// The cost limit of an evaluation's mean cost: algorithm.cost_limit per robot (as best.pb).
double CostLimit(const proto::TrainConfig& resolved) {
  return resolved.algorithm().cost_limit() * resolved.robots();
}

// "AMD EPYC (family 26)": /proc/cpuinfo's model name and cpu family.
std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model, family;
  while (std::getline(in, line) && (model.empty() || family.empty())) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key(absl::StripAsciiWhitespace(line.substr(0, colon)));
    const std::string value(absl::StripAsciiWhitespace(line.substr(colon + 1)));
    if (key == "model name" && model.empty()) model = value;
    if (key == "cpu family" && family.empty()) family = value;
  }
  if (model.empty()) return "unknown";
  return family.empty() ? model : absl::StrFormat("%s (family %s)", model, family);
}

// Whether `path` can be written, without creating anything: its nearest existing ancestor
// is a directory this process may write in.
absl::Status CheckOutWritable(const std::string& path) {
  std::error_code error;
  std::filesystem::path p = std::filesystem::absolute(path, error);
  while (!p.empty() && !std::filesystem::exists(p, error)) p = p.parent_path();
  if (!std::filesystem::is_directory(p, error)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--out: cannot write '%s': '%s' is not a directory", path, p.string()));
  }
  if (::access(p.c_str(), W_OK | X_OK) != 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--out: cannot write '%s': no write permission in '%s'", path, p.string()));
  }
  return absl::OkStatus();
}

absl::Status CreateOut(const std::string& out) {
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--out: cannot create '%s': %s", out, error.message()));
  }
  if (!CanWriteFile(out + "/results.md")) {
    return absl::InvalidArgumentError(absl::StrFormat("--out: cannot write in '%s'", out));
  }
  return absl::OkStatus();
}

// Writes `contents` to `path` unless it already holds exactly that.
absl::Status WriteIfChanged(const std::string& path, const std::string& contents) {
  absl::StatusOr<std::string> old = io::ReadFile(path);
  if (old.ok() && *old == contents) return absl::OkStatus();
  return io::WriteFileAtomically(path, contents);
}

class Comparison {
 public:
  Comparison(const CompareOptions& options, ComparePlan plan)
      : o_(options), plan_(std::move(plan)) {}

  int Run();

 private:
  using Clock = std::chrono::steady_clock;

  // Takes runs in plan order until none is left, a stop is requested or a run failed: trains
  // each (unless done) and evaluates it, then rewrites the tables. One per --jobs thread.
  void Worker();
  // With several jobs, on the calling thread until the workers are done: every
  // --progress-every seconds a line per run in training (env steps, speed, ETA).
  void Watch();
  // Train and EnsureHeldout of plan_.runs[i]; false when a stop request ended its training.
  absl::StatusOr<bool> Complete(size_t i);
  // Trains plan_.runs[i] to its budget; false when a stop request ended it first. `tag`
  // starts its lines ("" with one job, "[i/N] " with several).
  absl::StatusOr<bool> Train(size_t i, const std::string& tag);
  // heldout.json of a done run (evaluated unless present for its checkpoint); prints a line.
  absl::Status EnsureHeldout(const PlannedRun& run, const std::string& tag);
  absl::Status EnsureScripted();
  std::vector<ScenarioRuns> Gather(double* total_wall_seconds) const;
  absl::Status WriteTables();
  absl::Status WriteCurves();
  bool CurvesMissing() const;
  std::string Tag(size_t i) const;

  const CompareOptions& o_;
  ComparePlan plan_;
  std::atomic<bool> changed_ = false;  // this invocation trained or evaluated something
  // Workers: the next run to take, the first failure, and the table writes (one at a time).
  std::mutex mu_;
  std::condition_variable workers_done_;
  size_t next_ = 0;       // guarded by mu_
  size_t running_ = 0;    // guarded by mu_: workers not yet returned (several jobs)
  absl::Status failure_;  // guarded by mu_
  // Per planned run, what Watch() shows of it while it trains.
  struct Live {
    std::atomic<int64_t> env_steps = 0;  // stored by its trainer
    bool training = false;               // guarded by mu_
    int64_t sampled_steps = 0;           // guarded by mu_: at the last line or its start
    Clock::time_point sampled_at;        // guarded by mu_
  };
  std::unique_ptr<Live[]> live_ = std::make_unique<Live[]>(plan_.runs.size());
};

std::string Comparison::Tag(size_t i) const {
  return o_.jobs > 1 ? absl::StrFormat("[%zu/%zu] ", i + 1, plan_.runs.size()) : "";
}

absl::StatusOr<bool> Comparison::Train(size_t i, const std::string& tag) {
  PlannedRun& run = plan_.runs[i];
  std::error_code error;
  if (run.state == RunState::kNew && run.clear_dir) {
    // No checkpoint: nothing to resume (PrepareRunDir would refuse a stray best.pb).
    std::filesystem::remove_all(run.dir, error);
    if (error) {
      return absl::InternalError(
          absl::StrFormat("cannot clear '%s' to restart it: %s", run.dir, error.message()));
    }
  }
  // With several jobs each run's progress goes to its own log, not to the shared terminal.
  std::FILE* progress = stderr;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(nullptr, &std::fclose);
  if (o_.jobs > 1) {
    const std::string path = run.dir + "/train.log";
    std::filesystem::create_directories(run.dir, error);
    log.reset(std::fopen(path.c_str(), "a"));
    if (log == nullptr) return absl::InternalError(absl::StrCat("cannot open '", path, "'"));
    std::setvbuf(log.get(), nullptr, _IOLBF, 0);
    progress = log.get();
    std::printf("  %sprogress: %s\n", tag.c_str(), path.c_str());
  }
  auto made = trainer::LocalTrainer::Create(
      run.config, {.out_dir = run.dir,
                   .resume = run.state == RunState::kResume,
                   .progress = progress,
                   .handle_signals = false,  // this command's StopSignalScope covers it
                   .env_steps = &live_[i].env_steps});
  if (!made.ok()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: %s", RunName(run), made.status().message()));
  }
  trainer::LocalTrainer& trainer = **made;
  PrintTrainingNotes(trainer.config());
  std::fflush(stdout);
  absl::StatusOr<trainer::TrainResult> ran = trainer.Run();
  if (!ran.ok()) {  // I/O, or a store refusing data: a failure, not bad input
    return absl::InternalError(
        absl::StrFormat("%s: training failed: %s", RunName(run), ran.status().message()));
  }
  const trainer::TrainResult& result = *ran;
  changed_ = true;
  run.checkpoint_steps = result.env_steps;
  std::printf("  %s%s at env step %lld of %lld in %.1f s (%lld episode(s) in total)\n", tag.c_str(),
              result.stopped ? "stopped" : "trained", static_cast<long long>(result.env_steps),
              static_cast<long long>(run.budget), result.seconds,
              static_cast<long long>(result.episodes));
  if (result.stopped) return false;
  run.state = RunState::kDone;
  return true;
}

absl::Status Comparison::EnsureHeldout(const PlannedRun& run, const std::string& tag) {
  const std::string path = HeldoutPath(run);
  if (StoredHeldout(path, o_.eval_episodes, o_.eval_seed, run.checkpoint_steps)) {
    std::printf("  %sheld-out evaluation present (%s)\n", tag.c_str(), path.c_str());
    return absl::OkStatus();
  }
  if (run.archived) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "'%s' is archived without its checkpoint and its heldout.json is not of %d episodes "
        "from seed %d; keep the archive's --eval-episodes and --eval-seed, or move the run "
        "folder away to redo the run",
        run.dir, o_.eval_episodes, o_.eval_seed));
  }
  auto r = EvaluateRunHeldout(run.dir, o_.eval_episodes, o_.eval_seed);
  if (!r.ok()) {  // the run was just trained or checked: a failure, not bad input
    return absl::InternalError(absl::StrCat(run.dir, ": ", r.status().message()));
  }
  UBSRL_RETURN_IF_ERROR(io::WriteFileAtomically(path, HeldoutJson(*r)));
  changed_ = true;
  std::printf("  %sheld-out, %d episodes from seed %llu: %s (%s)\n", tag.c_str(), o_.eval_episodes,
              static_cast<unsigned long long>(o_.eval_seed), DescribeHeldout(*r).c_str(),
              path.c_str());
  return absl::OkStatus();
}

// The outcome and figures of two summaries of the same episodes agree (their timings may not).
bool SameFigures(const proto::SimSummary& a, const proto::SimSummary& b) {
  return a.robots() == b.robots() && a.episodes() == b.episodes() &&
         a.mean_return() == b.mean_return() && a.mean_cost() == b.mean_cost() &&
         a.success_rate() == b.success_rate() && a.risk_rate() == b.risk_rate() &&
         a.timeout_rate() == b.timeout_rate() && a.mean_steps() == b.mean_steps();
}

absl::Status Comparison::EnsureScripted() {
  for (const std::string& scenario : plan_.scenarios) {
    const auto first = std::ranges::find(plan_.runs, scenario, &PlannedRun::scenario);
    const int robots = first->resolved.robots();
    const std::string path = ScriptedPath(o_, scenario);
    // Evaluated again at every invocation (about a second a scenario), and stored when its
    // figures differ: a stored result would outlive a change of the scenario's rules.
    absl::StatusOr<HeldoutResult> r =
        EvaluateScriptedHeldout(scenario, robots, o_.eval_episodes, o_.eval_seed);
    if (!r.ok()) {
      return absl::InternalError(absl::StrCat("scripted ", scenario, ": ", r.status().message()));
    }
    const auto stored = StoredHeldout(path, o_.eval_episodes, o_.eval_seed, /*env_steps=*/-1);
    if (stored && SameFigures(stored->summary, r->summary)) continue;
    std::error_code error;
    std::filesystem::create_directories(o_.out + "/scripted", error);
    UBSRL_RETURN_IF_ERROR(io::WriteFileAtomically(path, HeldoutJson(*r)));
    changed_ = true;
    std::printf("scripted policy on %s, %d episodes from seed %llu: %s (%s)\n", scenario.c_str(),
                o_.eval_episodes, static_cast<unsigned long long>(o_.eval_seed),
                DescribeHeldout(*r).c_str(), path.c_str());
  }
  return absl::OkStatus();
}

std::vector<ScenarioRuns> Comparison::Gather(double* total_wall_seconds) const {
  *total_wall_seconds = 0;
  std::vector<ScenarioRuns> tables;
  for (const std::string& scenario : plan_.scenarios) {
    ScenarioRuns& sc = tables.emplace_back();
    sc.scenario = scenario;
    const auto first = std::ranges::find(plan_.runs, scenario, &PlannedRun::scenario);
    sc.scripted_cost_limit = CostLimit(first->resolved);
    if (auto h = plan_.horizon_steps.find(scenario); h != plan_.horizon_steps.end()) {
      sc.horizon_steps = h->second;
    }
    if (auto s = StoredHeldout(ScriptedPath(o_, scenario), o_.eval_episodes, o_.eval_seed, -1)) {
      sc.scripted = Figures(*s);
    }
    for (const std::string& algo : plan_.algos) {
      AlgorithmRuns& a = sc.algorithms.emplace_back();
      a.algo = algo;
      a.has_recovery_tier = algo::AlgorithmUsesUnsafeStore(algo);
      a.seeds_planned = o_.seeds;
      for (const PlannedRun& run : plan_.runs) {
        if (run.scenario != scenario || run.algo != algo) continue;
        a.budget = run.budget;
        SeedRun& r = a.runs.emplace_back();
        r.seed = run.seed;
        r.cost_limit = CostLimit(run.resolved);
        if (auto h = StoredHeldout(HeldoutPath(run), o_.eval_episodes, o_.eval_seed, run.budget)) {
          r.heldout = Figures(*h);
        }
        r.evals = ReadEvalPoints(run.dir).value_or(std::vector<EvalPoint>{});
        r.episodes = ReadEpisodePoints(run.dir).value_or(std::vector<EpisodePoint>{});
        for (const EpisodePoint& p : r.episodes) *total_wall_seconds += p.wall_seconds;
      }
    }
  }
  return tables;
}

absl::Status Comparison::WriteTables() {
  TableHeader header;
  const std::vector<ScenarioRuns> tables = Gather(&header.total_wall_seconds);
  header.budget = BudgetText(plan_);
  header.eval_episodes = o_.eval_episodes;
  header.eval_seed = o_.eval_seed;
  header.cpu = CpuModel();
  header.command = ReproduceCommand(o_, plan_);
  UBSRL_RETURN_IF_ERROR(WriteIfChanged(o_.out + "/results.csv", ResultsCsv(tables)));
  return WriteIfChanged(o_.out + "/results.md", ResultsMarkdown(tables, header));
}

absl::Status Comparison::WriteCurves() {
  for (const std::string& scenario : plan_.scenarios) {
    std::vector<RunGroup> groups;
    for (const std::string& algo : plan_.algos) {
      RunGroup group{.label = algo};
      for (const PlannedRun& run : plan_.runs) {
        if (run.scenario != scenario || run.algo != algo) continue;
        auto evals = ReadEvalPoints(run.dir);  // PlotRunGroups refuses a run without any
        if (evals.ok() && !evals->empty()) group.run_dirs.push_back(run.dir);
      }
      if (!group.run_dirs.empty()) groups.push_back(std::move(group));
    }
    if (groups.empty()) continue;
    const std::string path = absl::StrCat(o_.out, "/curves-", scenario, ".svg");
    const absl::Status s = PlotRunGroups(
        groups, {.title = absl::StrFormat("%s: deterministic training evaluations", scenario)},
        path);
    if (absl::IsInvalidArgument(s)) {  // runs that cannot share a plot; the tables stand
      PrintError(absl::StrFormat("note: %s not drawn: %s", path, s.message()));
    } else if (!s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

bool Comparison::CurvesMissing() const {
  std::error_code error;
  return std::ranges::any_of(plan_.scenarios, [&](const std::string& scenario) {
    return !std::filesystem::exists(absl::StrCat(o_.out, "/curves-", scenario, ".svg"), error);
  });
}

absl::StatusOr<bool> Comparison::Complete(size_t i) {
  PlannedRun& run = plan_.runs[i];
  const std::string tag = Tag(i);
  if (run.state != RunState::kDone) {
    UBSRL_ASSIGN_OR_RETURN(const bool finished, Train(i, tag));
    if (!finished) return false;
  }
  UBSRL_RETURN_IF_ERROR(EnsureHeldout(run, tag));
  return true;
}

void Comparison::Worker() {
  const size_t total = plan_.runs.size();
  for (;;) {
    size_t i = 0;
    {
      std::lock_guard lock(mu_);
      if (!failure_.ok() || StopRequested() || next_ == total) return;
      i = next_++;
      const PlannedRun& run = plan_.runs[i];
      std::printf("[%zu/%zu] %s: %s%s%s\n", i + 1, total, RunName(run).c_str(),
                  DescribeState(run).c_str(), run.clear_dir ? kClearedNote : "",
                  run.final_eval_missing ? " (eval.csv has no evaluation at that step)" : "");
      std::fflush(stdout);
      Live& live = live_[i];
      live.env_steps.store(run.checkpoint_steps, std::memory_order_relaxed);
      live.training = run.state != RunState::kDone;
      live.sampled_steps = run.checkpoint_steps;
      live.sampled_at = Clock::now();
    }
    absl::StatusOr<bool> completed = Complete(i);
    std::lock_guard lock(mu_);
    live_[i].training = false;
    absl::Status status = completed.status();
    if (status.ok() && *completed && changed_) status = WriteTables();
    if (status.ok() && *completed && changed_) status = WriteCurves();
    std::fflush(stdout);
    if (!status.ok()) {
      if (failure_.ok()) failure_ = status;
      RequestStop();  // the runs training beside this one stop at a checkpoint
      return;
    }
    if (!*completed) return;  // stopped
  }
}

void Comparison::Watch() {
  const auto every = std::chrono::duration<double>(o_.progress_every);
  std::unique_lock lock(mu_);
  while (!workers_done_.wait_for(lock, every, [this] { return running_ == 0; })) {
    const Clock::time_point now = Clock::now();
    for (size_t i = 0; i < plan_.runs.size(); ++i) {
      Live& live = live_[i];
      if (!live.training) continue;
      const PlannedRun& run = plan_.runs[i];
      const int64_t steps = live.env_steps.load(std::memory_order_relaxed);
      const double seconds = std::chrono::duration<double>(now - live.sampled_at).count();
      const double speed =
          seconds > 0 ? static_cast<double>(steps - live.sampled_steps) / seconds : 0;
      const std::string eta =
          speed > 0
              ? ", ETA " + trainer::FormatDuration(static_cast<double>(run.budget - steps) / speed)
              : "";
      std::printf(
          "  %s%s: env step %lld of %lld (%.1f%%), %.0f steps/s%s\n", Tag(i).c_str(),
          RunName(run).c_str(), static_cast<long long>(steps), static_cast<long long>(run.budget),
          100.0 * static_cast<double>(steps) / static_cast<double>(run.budget), speed, eta.c_str());
      live.sampled_steps = steps;
      live.sampled_at = now;
    }
    std::fflush(stdout);
  }
}

int Comparison::Run() {
  StopSignalScope signals;
  const size_t total = plan_.runs.size();
  absl::Status status = EnsureScripted();
  if (status.ok()) {
    const size_t jobs = std::min<size_t>(static_cast<size_t>(std::max(o_.jobs, 1)), total);
    if (o_.jobs <= 1) {
      Worker();  // the trainer's own progress line on stderr
    } else {
      running_ = jobs;
      std::vector<std::jthread> workers;
      for (size_t j = 0; j < jobs; ++j) {
        workers.emplace_back([this] {
          Worker();
          std::lock_guard lock(mu_);
          --running_;
          workers_done_.notify_all();
        });
      }
      Watch();
    }  // joins the workers
    std::lock_guard lock(mu_);
    status = failure_;
  }
  if (!status.ok()) {
    PrintError(std::string(status.message()));
    return absl::IsInvalidArgument(status) ? kExitUsage : kExitFailure;
  }
  const bool complete = std::ranges::all_of(
      plan_.runs, [](const PlannedRun& r) { return r.state == RunState::kDone; });
  if (absl::Status s = WriteTables(); !s.ok()) {
    PrintError("writing the tables: " + std::string(s.message()));
    return kExitFailure;
  }
  // After a stop the loop has not drawn the stopped run's last evaluations yet.
  if ((changed_ && !complete) || CurvesMissing()) {
    if (absl::Status s = WriteCurves(); !s.ok()) {
      PrintError("writing the curves: " + std::string(s.message()));
      return kExitFailure;
    }
  }
  if (!complete) {
    std::printf(
        "stopped; the runs in training have their checkpoints: rerun the same command to "
        "continue (tables so far: %s/results.md)\n",
        o_.out.c_str());
    return kExitStopped;
  }
  std::printf("all %zu runs done; tables: %s/results.md and %s/results.csv\n", total,
              o_.out.c_str(), o_.out.c_str());
  return kExitOk;
}

void PrintPlan(const CompareOptions& o, const ComparePlan& plan) {
  std::printf("%zu scenario(s) x %zu algorithm(s) x %d seed(s) = %zu runs in %s/runs\n",
              plan.scenarios.size(), plan.algos.size(), o.seeds, plan.runs.size(), o.out.c_str());
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    const PlannedRun& run = plan.runs[i];
    std::printf("[%zu/%zu] %s: %s%s (%s; config: %s)\n", i + 1, plan.runs.size(),
                RunName(run).c_str(), DescribeState(run).c_str(), run.clear_dir ? kClearedNote : "",
                run.dir.c_str(),
                run.config_file.empty() ? "built-in defaults" : run.config_file.c_str());
  }
}

int RunCompare(const CompareOptions& o) {
  if (absl::Status s = CheckOutWritable(o.out); !s.ok()) {
    PrintError(std::string(s.message()));
    return kExitUsage;
  }
  absl::StatusOr<ComparePlan> plan = PlanComparison(o);
  if (!plan.ok()) {
    PrintError(std::string(plan.status().message()));
    return kExitUsage;
  }
  if (o.dry_run) {
    PrintPlan(o, *plan);
    return kExitOk;
  }
  if (absl::Status s = CreateOut(o.out); !s.ok()) {
    PrintError(std::string(s.message()));
    return kExitUsage;
  }
  // One comparison at a time per OUT: two would train the same runs into the same folders.
  const std::string lock_path = o.out + "/.compare.lock";
  const int lock = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX | LOCK_NB) != 0) {
    PrintError(absl::StrFormat("--out: '%s' is in use by another `ubsrl compare` (%s is locked)",
                               o.out, lock_path));
    if (lock >= 0) ::close(lock);
    return kExitUsage;
  }
  const absl::Cleanup unlock = [lock] { ::close(lock); };
  return Comparison(o, *std::move(plan)).Run();
}

}  // namespace

void AddCompareCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* c = app.add_subcommand(
      "compare",
      "train, evaluate and tabulate every scenario x algorithm x seed (the paper's Tables 2-3); "
      "resumable, Ctrl-C stops with a checkpoint, exit 3");
  c->add_option("--scenarios", o->scenarios, "comma-separated scenario names, e.g. circle,goal")
      ->required();
  c->add_option("--algos", o->algos, "comma-separated algorithms, e.g. ubsrl,td3_lag")->required();
  c->add_option("--seeds", o->seeds, "seeds 1..K of every scenario x algorithm")
      ->check(CLI::Range(1, 1000));
  c->add_option("--steps", o->steps, "env steps of every run (default: each config's)")
      ->check(CLI::PositiveNumber);
  c->add_option("--budget", o->budgets, "env steps of ALGO's runs (over --steps); repeatable")
      ->type_name("ALGO=N")
      ->default_str("");
  c->add_option("--config-dir", o->config_dir,
                "configs named SCENARIO_ALGO.pbtxt, else SCENARIO.pbtxt for every algorithm "
                "without its own; without either, the built-in defaults (as `ubsrl train "
                "--scenario S --algo A`)");
  c->add_option("--out", o->out, "output: runs/SCENARIO/ALGO/sSEED, scripted/, results.csv/.md");
  c->add_option("--eval-episodes", o->eval_episodes, "held-out episodes per finished run")
      ->check(CLI::Range(1, 100000));
  c->add_option("--eval-seed", o->eval_seed, "seed of the first held-out episode")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--jobs", o->jobs,
                "runs trained at once, each with its progress in RUN/train.log (the same "
                "results as one at a time)")
      ->check(CLI::Range(1, 256));
  c->add_option("--progress-every", o->progress_every,
                "with --jobs 2 or more: seconds between the lines of the runs in training")
      ->check(CLI::PositiveNumber);
  c->add_flag("--checkpoint-replay", o->checkpoint_replay,
              "every run's replay stores go into its checkpoints, so that a stopped run resumes "
              "with the data it had (disk: RUN/replay-*.bin, the size of the stores)");
  c->add_flag("--dry-run", o->dry_run, "print the plan (each run: new, resume or done) and exit");
  c->callback([o, exit_code] { *exit_code = RunCompare(*o); });
}

}  // namespace ubsrl::tool

#include "server/tool/compare_plan.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <system_error>
#include <tuple>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "common/algo/config_validation.h"
#include "common/io/atomic_file.h"
#include "common/status.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "server/tool/config_flags.h"
#include "server/tool/heldout_eval.h"
#include "server/trainer/checkpoint_policy.h"
#include "server/trainer/memory_budget.h"
#include "server/trainer/run_config.h"
#include "server/trainer/run_dir.h"
#include "sim/registry.h"

namespace ubsrl::tool {
namespace {

std::string Quoted(const std::vector<std::string>& names) {
  std::vector<std::string> quoted;
  for (const std::string& n : names) quoted.push_back("'" + n + "'");
  return absl::StrJoin(quoted, ", ");
}

// The names of a comma-separated list, each one of `known`.
absl::StatusOr<std::vector<std::string>> ParseNames(const std::string& flag,
                                                    const std::string& text,
                                                    const std::vector<std::string>& known,
                                                    const char* kind) {
  std::vector<std::string> names, unknown;
  for (absl::string_view piece : absl::StrSplit(text, ',')) {
    const std::string name(absl::StripAsciiWhitespace(piece));
    if (name.empty()) {
      return absl::InvalidArgumentError(absl::StrFormat("%s: an empty name in '%s'", flag, text));
    }
    if (std::ranges::find(names, name) != names.end()) {
      return absl::InvalidArgumentError(absl::StrFormat("%s: '%s' is listed twice", flag, name));
    }
    names.push_back(name);
    if (std::ranges::find(known, name) == known.end()) unknown.push_back(name);
  }
  if (!unknown.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: unknown %s %s (known: %s)", flag, kind,
                                                      Quoted(unknown), absl::StrJoin(known, ", ")));
  }
  return names;
}

// --budget ALGO=N, each of an algorithm in `algos`.
absl::StatusOr<std::map<std::string, int64_t>> ParseBudgets(const std::vector<std::string>& specs,
                                                            const std::vector<std::string>& algos) {
  std::map<std::string, int64_t> budgets;
  for (const std::string& spec : specs) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "--budget: '%s' is not ALGO=N (an algorithm and its env steps, e.g. td3_lag=50000)",
          spec));
    }
    const std::string algo = spec.substr(0, eq);
    const std::vector<std::string>& known = algo::AlgorithmNames();
    if (std::ranges::find(known, algo) == known.end()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("--budget: unknown algorithm '%s' in '%s' (known: %s)", algo, spec,
                          absl::StrJoin(known, ", ")));
    }
    if (std::ranges::find(algos, algo) == algos.end()) {
      return absl::InvalidArgumentError(absl::StrFormat("--budget: '%s' is not among --algos (%s)",
                                                        algo, absl::StrJoin(algos, ", ")));
    }
    int64_t steps = 0;
    if (!absl::SimpleAtoi(spec.substr(eq + 1), &steps) || steps <= 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("--budget: '%s': the env steps must be a positive integer", spec));
    }
    if (!budgets.emplace(algo, steps).second) {
      return absl::InvalidArgumentError(absl::StrFormat("--budget: '%s' is given twice", algo));
    }
  }
  return budgets;
}

// The config of every seed's run of `algo` on `scenario`, before its seed is set: from
// --config-dir's SCENARIO_ALGO.pbtxt, else its SCENARIO.pbtxt (the settings that every algorithm
// without a file of its own shares on that scenario, e.g. one network size for all), else the
// built-in defaults; `file` names the one used (empty: the defaults).
absl::StatusOr<proto::TrainConfig> BaseConfig(const CompareOptions& o, const std::string& scenario,
                                              const std::string& algo,
                                              const std::map<std::string, int64_t>& budgets,
                                              std::string* file) {
  file->clear();
  bool shared = false;  // SCENARIO.pbtxt: the settings every algorithm takes on `scenario`
  if (!o.config_dir.empty()) {
    const std::string own = absl::StrCat(o.config_dir, "/", scenario, "_", algo, ".pbtxt");
    const std::string common = absl::StrCat(o.config_dir, "/", scenario, ".pbtxt");
    std::error_code error;
    if (std::filesystem::exists(own, error)) {
      *file = own;
    } else if (std::filesystem::exists(common, error)) {
      *file = common;
      shared = true;
    }
  }
  if (!file->empty()) {
    auto loaded = algo::LoadTrainConfig(*file);
    if (!loaded.ok()) return WithContext("--config-dir", loaded.status());
    if (loaded->has_scenario() && loaded->scenario() != scenario) {
      return absl::InvalidArgumentError(
          absl::StrFormat("--config-dir: '%s' sets scenario '%s', but its name says '%s'", *file,
                          loaded->scenario(), scenario));
    }
    if (shared && loaded->algorithm().has_algo()) {
      const std::string& set = loaded->algorithm().algo();
      return absl::InvalidArgumentError(absl::StrFormat(
          "--config-dir: '%s' is the config of every algorithm on %s without a file of its own, "
          "so it must leave algorithm.algo out (it sets '%s'; %s_%s.pbtxt would be %s's own)",
          *file, scenario, set, scenario, set, set));
    }
    if (loaded->algorithm().has_algo() && loaded->algorithm().algo() != algo) {
      return absl::InvalidArgumentError(
          absl::StrFormat("--config-dir: '%s' sets algorithm '%s', but its name says '%s'", *file,
                          loaded->algorithm().algo(), algo));
    }
  }
  const ConfigFlags flags{.config = *file, .scenario = scenario, .algo = algo};
  auto config = BuildConfig(flags, /*resume=*/false, /*out_dir=*/"");
  const std::string source = file->empty() ? "the built-in defaults" : "'" + *file + "'";
  if (!config.ok()) {
    return WithContext(absl::StrFormat("%s %s (%s)", scenario, algo, source), config.status());
  }
  const auto budget = budgets.find(algo);
  config->set_steps(budget != budgets.end() ? budget->second : o.steps.value_or(config->steps()));
  // Not a learning setting (it may differ on resume, trainer::CheckResumable): archived and
  // checkpointed runs of either setting count as the same config.
  if (o.checkpoint_replay) config->set_checkpoint_replay(true);
  return config;
}

// The last eval.csv row's step; -1 without one.
int64_t LastEvalStep(const std::string& run_dir) {
  auto points = ReadEvalPoints(run_dir);
  return points.ok() && !points->empty() ? points->back().step : -1;
}

// Integer config fields that default to 0 mean "filled in when the run starts" (robots: the
// scenario's count; algorithm.episode_steps: its max_steps). Where `request` leaves one at 0,
// it takes `filled`'s value (a checkpoint's config, written after the filling), so that a
// comparison of the two sees only what the user changed. Recurses into the message fields
// both hold.
void TakeFilledIn(const google::protobuf::Message& filled, google::protobuf::Message* request) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Descriptor* d = request->GetDescriptor();
  const google::protobuf::Reflection* to = request->GetReflection();
  const google::protobuf::Reflection* from = filled.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (f->is_repeated()) continue;
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_MESSAGE:
        if (from->HasField(filled, f) && to->HasField(*request, f)) {
          TakeFilledIn(from->GetMessage(filled, f), to->MutableMessage(request, f));
        }
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        if (f->default_value_int32() == 0 && to->GetInt32(*request, f) == 0) {
          to->SetInt32(request, f, from->GetInt32(filled, f));
        }
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        if (f->default_value_int64() == 0 && to->GetInt64(*request, f) == 0) {
          to->SetInt64(request, f, from->GetInt64(filled, f));
        }
        break;
      default:
        break;
    }
  }
}

// A run archived without its checkpoint (config.pbtxt, eval.csv, episodes.csv and
// heldout.json kept, as deploy/bench/compare-tables.sh keeps them in docs/results/): done when
// its config is the requested one and heldout.json evaluates the checkpoint at the budget;
// refused when either differs (it cannot be resumed or evaluated again); nullopt when the
// folder is not such an archive.
absl::StatusOr<std::optional<int64_t>> ArchivedSteps(const PlannedRun& run) {
  const trainer::RunDir dir(run.dir);
  const std::string heldout_path = run.dir + "/heldout.json";
  std::error_code error;
  if (!std::filesystem::exists(heldout_path, error) ||
      !std::filesystem::exists(dir.config(), error)) {
    return std::nullopt;
  }
  const std::string redo = "; move the run folder away to redo the run";
  absl::StatusOr<std::string> text = io::ReadFile(heldout_path);
  if (!text.ok()) return absl::InvalidArgumentError(absl::StrCat(text.status().message(), redo));
  absl::StatusOr<HeldoutResult> heldout = ParseHeldoutJson(*text);
  if (!heldout.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(heldout_path, ": ", heldout.status().message(), redo));
  }
  absl::StatusOr<proto::TrainConfig> config = algo::LoadTrainConfig(dir.config());
  if (!config.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(config.status().message(), redo));
  }
  const proto::TrainConfig archived = trainer::ResolveConfig(*config, run.resolved.robots());
  proto::TrainConfig requested = run.resolved;
  TakeFilledIn(archived, &requested);
  if (absl::Status s = trainer::CheckResumable(archived, requested); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "'", run.dir, "' holds an archived run (no checkpoint) of another config: ", s.message(),
        redo));
  }
  if (heldout->checkpoint_env_steps != run.budget) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "'%s' holds a run archived at env step %d without its checkpoint, which cannot go on to "
        "a budget of %d%s",
        run.dir, heldout->checkpoint_env_steps, run.budget, redo));
  }
  return heldout->checkpoint_env_steps;
}

// Where `run`'s folder stands (state, checkpoint step), or why it cannot be continued.
absl::Status Inspect(PlannedRun* run) {
  const trainer::RunDir dir(run->dir);
  absl::StatusOr<proto::Checkpoint> checkpoint = trainer::ReadCheckpoint(dir.checkpoint());
  std::error_code error;
  if (absl::IsNotFound(checkpoint.status())) {
    UBSRL_ASSIGN_OR_RETURN(const std::optional<int64_t> archived, ArchivedSteps(*run));
    if (archived) {
      run->state = RunState::kDone;
      run->archived = true;
      run->checkpoint_steps = *archived;
      return absl::OkStatus();
    }
    run->state = RunState::kNew;
    run->clear_dir =
        std::filesystem::exists(run->dir, error) && !std::filesystem::is_empty(run->dir, error);
    return absl::OkStatus();
  }
  const std::string redo = "; move the run folder away to redo the run";
  if (!checkpoint.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(checkpoint.status().message(), redo));
  }
  // Resolved again, as LearningLoop does: fields added since the checkpoint compare at their
  // defaults.
  const proto::TrainConfig checkpointed =
      trainer::ResolveConfig(checkpoint->config(), run->resolved.robots());
  proto::TrainConfig requested = run->resolved;
  TakeFilledIn(checkpointed, &requested);
  if (absl::Status s = trainer::CheckResumable(checkpointed, requested); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", run->dir, "' holds a run of another config: ", s.message(), redo));
  }
  run->checkpoint_steps = checkpoint->env_steps();
  if (run->checkpoint_steps > run->budget) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "'%s' holds a checkpoint at env step %d, past its budget of %d (a lower budget needs "
        "another --out)",
        run->dir, run->checkpoint_steps, run->budget));
  }
  if (run->checkpoint_steps < run->budget) {
    run->state = RunState::kResume;
    return absl::OkStatus();
  }
  run->state = RunState::kDone;
  run->final_eval_missing =
      checkpoint->config().eval_episodes() > 0 && LastEvalStep(run->dir) != run->checkpoint_steps;
  return absl::OkStatus();
}

// The rows of `path` as the values of `columns`, in file order.
absl::StatusOr<std::vector<std::vector<double>>> ReadColumns(
    const std::string& path, const std::vector<std::string>& columns) {
  std::vector<std::vector<double>> rows;
  absl::StatusOr<std::string> text = io::ReadFile(path);
  if (absl::IsNotFound(text.status())) return rows;
  if (!text.ok()) return text.status();
  const std::vector<absl::string_view> lines = absl::StrSplit(*text, '\n', absl::SkipEmpty());
  if (lines.empty()) return rows;
  const std::vector<absl::string_view> header = absl::StrSplit(lines[0], ',');
  std::vector<size_t> index;
  for (const std::string& c : columns) {
    const auto at = std::ranges::find(header, c);
    if (at == header.end()) {
      return absl::FailedPreconditionError(absl::StrFormat("'%s' has no column '%s'", path, c));
    }
    index.push_back(static_cast<size_t>(at - header.begin()));
  }
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<absl::string_view> fields = absl::StrSplit(lines[i], ',');
    if (fields.size() != header.size()) continue;  // a line being written
    std::vector<double> row;
    for (size_t k : index) {
      double v = 0;
      if (!absl::SimpleAtod(fields[k], &v)) break;
      row.push_back(v);
    }
    if (row.size() == index.size()) rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::string RunFolder(const std::string& out, const std::string& scenario, const std::string& algo,
                      uint64_t seed) {
  return absl::StrFormat("%s/runs/%s/%s/s%d", out, scenario, algo, seed);
}

std::string DescribeState(const PlannedRun& run) {
  switch (run.state) {
    case RunState::kNew:
      return absl::StrFormat("new, budget %d", run.budget);
    case RunState::kResume:
      return absl::StrFormat("resume at %d of %d", run.checkpoint_steps, run.budget);
    case RunState::kDone:
      return absl::StrFormat("done at %d of %d%s", run.checkpoint_steps, run.budget,
                             run.archived ? " (archived, without its checkpoint)" : "");
  }
  return "";
}

absl::StatusOr<ComparePlan> PlanComparison(const CompareOptions& o) {
  ComparePlan plan;
  auto scenarios = ParseNames("--scenarios", o.scenarios, sim::ScenarioNames(), "scenario(s)");
  auto algos = ParseNames("--algos", o.algos, algo::AlgorithmNames(), "algorithm(s)");
  if (!scenarios.ok() && !algos.ok()) {  // both named at once
    return absl::InvalidArgumentError(
        absl::StrCat(scenarios.status().message(), "; ", algos.status().message()));
  }
  if (!scenarios.ok()) return scenarios.status();
  if (!algos.ok()) return algos.status();
  plan.scenarios = *std::move(scenarios);
  plan.algos = *std::move(algos);
  UBSRL_ASSIGN_OR_RETURN(const auto budgets, ParseBudgets(o.budgets, plan.algos));
  std::error_code error;
  if (!o.config_dir.empty() && !std::filesystem::is_directory(o.config_dir, error)) {
    return absl::InvalidArgumentError("--config-dir: '" + o.config_dir + "' is not a directory");
  }
  // Configs per (scenario, algorithm), then the runs in plan order.
  std::map<std::pair<std::string, std::string>, std::pair<proto::TrainConfig, std::string>> bases;
  for (const std::string& scenario : plan.scenarios) {
    for (const std::string& algo : plan.algos) {
      std::string file;
      UBSRL_ASSIGN_OR_RETURN(proto::TrainConfig config,
                             BaseConfig(o, scenario, algo, budgets, &file));
      bases[{scenario, algo}] = {std::move(config), file};
    }
  }
  for (const std::string& scenario : plan.scenarios) {
    for (int s = 1; s <= o.seeds; ++s) {
      for (const std::string& algo : plan.algos) {
        const auto& [base, file] = bases[{scenario, algo}];
        PlannedRun run;
        run.scenario = scenario;
        run.algo = algo;
        run.seed = static_cast<uint64_t>(s);
        run.dir = RunFolder(o.out, scenario, algo, run.seed);
        run.config_file = file;
        run.config = base;
        run.config.set_seed(run.seed);
        run.budget = run.config.steps();
        const std::string what =
            absl::StrFormat("%s %s (%s)", scenario, algo,
                            file.empty() ? "the built-in defaults" : "'" + file + "'");
        UBSRL_RETURN_IF_ERROR(WithContext(what, algo::ValidateTrainConfig(run.config)));
        auto made = sim::MakeScenario(scenario, {.num_robots = run.config.robots()});
        if (!made.ok()) return WithContext(what, made.status());
        const sim::ScenarioSpec& spec = (*made)->spec();
        if (spec.judged_at_horizon) plan.horizon_steps[scenario] = spec.max_steps;
        run.resolved = trainer::ResolveConfig(run.config, spec.num_robots);
        const algo::EnvDims dims = trainer::EnvDimsOf(spec);
        UBSRL_RETURN_IF_ERROR(
            WithContext(what, algo::ValidateAlgorithmConfig(run.resolved.algorithm(), dims)));
        const int jobs = std::max(o.jobs, 1);
        const std::string share =
            jobs == 1 ? what
                      : absl::StrFormat("%s (with --jobs %d, a run has 1/%d of the memory)", what,
                                        jobs, jobs);
        UBSRL_RETURN_IF_ERROR(WithContext(
            share,
            trainer::CheckMemoryBudget(run.resolved, dims, trainer::MachineMemoryBytes() / jobs)));
        if (absl::Status st = Inspect(&run); !st.ok()) {
          return absl::InvalidArgumentError(st.message());
        }
        plan.runs.push_back(std::move(run));
      }
    }
  }
  return plan;
}

std::string ReproduceCommand(const CompareOptions& o, const ComparePlan& plan) {
  std::string c =
      absl::StrFormat("ubsrl compare --scenarios %s --algos %s --seeds %d",
                      absl::StrJoin(plan.scenarios, ","), absl::StrJoin(plan.algos, ","), o.seeds);
  if (o.steps) absl::StrAppend(&c, " --steps ", *o.steps);
  for (const std::string& b : o.budgets) absl::StrAppend(&c, " --budget ", b);
  if (!o.config_dir.empty()) absl::StrAppend(&c, " --config-dir ", o.config_dir);
  if (o.checkpoint_replay) absl::StrAppend(&c, " --checkpoint-replay");
  absl::StrAppend(&c, " --out ", o.out, " --eval-episodes ", o.eval_episodes, " --eval-seed ",
                  o.eval_seed);
  return c;
}

std::string BudgetText(const ComparePlan& plan) {
  std::map<int64_t, int> counts;
  for (const PlannedRun& r : plan.runs) ++counts[r.budget];
  int64_t common = 0;
  int most = 0;
  for (const auto& [budget, n] : counts) {
    if (n > most) std::tie(common, most) = std::pair(budget, n);
  }
  std::vector<std::string> others;
  for (const PlannedRun& r : plan.runs) {
    const std::string item = absl::StrFormat("%s %s: %d", r.scenario, r.algo, r.budget);
    if (r.budget != common && std::ranges::find(others, item) == others.end()) {
      others.push_back(item);
    }
  }
  std::string text = absl::StrFormat("%d env steps per run", common);
  if (!others.empty()) absl::StrAppend(&text, " (", absl::StrJoin(others, ", "), ")");
  return text;
}

absl::StatusOr<std::vector<EvalPoint>> ReadEvalPoints(const std::string& run_dir) {
  UBSRL_ASSIGN_OR_RETURN(const auto rows, ReadColumns(trainer::RunDir(run_dir).eval(),
                                                      {"step", "mean_return", "mean_cost"}));
  std::vector<EvalPoint> points;
  for (const std::vector<double>& r : rows) {
    points.push_back({.step = static_cast<int64_t>(r[0]), .mean_return = r[1], .mean_cost = r[2]});
  }
  return points;
}

absl::StatusOr<std::vector<EpisodePoint>> ReadEpisodePoints(const std::string& run_dir) {
  UBSRL_ASSIGN_OR_RETURN(
      const auto rows, ReadColumns(trainer::RunDir(run_dir).episodes(), {"step", "wall_seconds"}));
  std::vector<EpisodePoint> points;
  for (const std::vector<double>& r : rows) {
    points.push_back({.step = static_cast<int64_t>(r[0]), .wall_seconds = r[1]});
  }
  return points;
}

}  // namespace ubsrl::tool

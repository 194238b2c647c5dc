#include "server/tool/heldout_eval.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <system_error>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/util/json_util.h"
#include "server/tool/episode_report.h"
#include "server/trainer/run_dir.h"
#include "sim/registry.h"

namespace ubsrl::tool {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A wrapper's value; NaN when unset (JSON null).
double OrNan(const google::protobuf::DoubleValue& v, bool set) { return set ? v.value() : kNan; }

// `snapshot` for `robots` robots: robot i gets trained robot (i mod count)'s actors.
void ResizeSnapshot(int robots, proto::PolicySnapshot* snapshot) {
  const int trained = snapshot->robots();
  proto::PolicySnapshot resized = *snapshot;
  resized.set_robots(robots);
  resized.clear_evolution_actors();
  resized.clear_recovery_actors();
  for (int i = 0; i < robots; ++i) {
    *resized.add_evolution_actors() = snapshot->evolution_actors(i % trained);
    if (snapshot->recovery_actors_size() > 0) {
      *resized.add_recovery_actors() = snapshot->recovery_actors(i % trained);
    }
  }
  *snapshot = std::move(resized);
}

}  // namespace

absl::StatusOr<RunPolicy> LoadRunPolicy(const std::string& run, bool best, int robots) {
  const trainer::RunDir dir(run);
  std::error_code error;
  if (!std::filesystem::is_directory(run, error)) {
    return absl::InvalidArgumentError("--run: '" + run +
                                      "' is not a run directory (written by `ubsrl train`)");
  }
  RunPolicy p;
  p.run = run;
  p.best = best;
  p.file = best ? dir.best() : dir.checkpoint();
  auto checkpoint = trainer::ReadCheckpoint(p.file);
  if (!checkpoint.ok()) {
    std::string hint;
    if (best && absl::IsNotFound(checkpoint.status())) {
      auto last = trainer::ReadCheckpoint(dir.checkpoint());
      if (last.ok() && last->config().eval_episodes() == 0) {
        hint = " (the run made no evaluation: its eval_episodes is 0)";
      } else if (last.ok()) {
        hint =
            " (the run has a checkpoint, but none of its evaluations had a mean cost within "
            "algorithm.cost_limit per robot)";
      }
    }
    return absl::InvalidArgumentError(std::string(checkpoint.status().message()) + hint);
  }
  p.checkpoint = *std::move(checkpoint);
  auto loaded = trainer::LoadCheckpointPolicy(p.checkpoint);
  if (!loaded.ok()) {
    return absl::InvalidArgumentError(p.file + ": " + std::string(loaded.status().message()));
  }
  p.loaded = *std::move(loaded);
  proto::PolicySnapshot snapshot;
  p.loaded.algorithm->ExportPolicy(&snapshot);
  const sim::ScenarioSpec& trained = p.loaded.scenario->spec();
  if (robots > 0 && robots != trained.num_robots) {
    auto other = sim::MakeScenario(trained.name, {.num_robots = robots});
    if (!other.ok())
      return absl::InvalidArgumentError("--robots: " + std::string(other.status().message()));
    const sim::ScenarioSpec& spec = (*other)->spec();
    if (spec.obs_dim != trained.obs_dim || spec.action_dim != trained.action_dim) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "--robots: %s's observation at %d robots has %d entries, at the %d the run trained "
          "with %d: its policy cannot act there",
          spec.name, robots, spec.obs_dim, trained.num_robots, trained.obs_dim));
    }
    p.other_robots = *std::move(other);
    ResizeSnapshot(robots, &snapshot);
  }
  auto acting = policy::Policy::Create(snapshot, /*max_envs=*/1);
  if (!acting.ok()) {
    return absl::InvalidArgumentError(p.file + ": " + std::string(acting.status().message()));
  }
  p.acting = *std::move(acting);
  return p;
}

LearnedPolicy::LearnedPolicy(const algo::Algorithm& algorithm, policy::Policy* policy,
                             StepObserver* observer)
    : policy_(policy),
      observer_(observer),
      tiers_(policy->dims().robots),
      recovery_(policy->dims().robots, algorithm.config().trigger_threshold()) {}

void LearnedPolicy::BeginEpisode(uint64_t seed) {
  rng_.Seed(seed);
  episode_start_ = true;
  if (observer_ != nullptr) observer_->BeginEpisode(seed);
}

void LearnedPolicy::Act(sim::Scenario& scenario, std::span<float> actions) {
  if (episode_start_) {
    recovery_.BeginEpisode(scenario.triggers());
    episode_start_ = false;
  }
  policy_->Act(scenario.observations(), scenario.triggers(), /*explore=*/false, rng_, actions,
               tiers_);
  for (algo::Tier t : tiers_) (t == algo::Tier::kRecovery ? recovery_steps_ : evolution_steps_)++;
  if (observer_ != nullptr) observer_->BeforeStep(scenario, actions, tiers_);
}

void LearnedPolicy::AfterStep(const sim::Scenario& scenario) {
  recovery_.Observe(scenario.triggers());
  if (observer_ != nullptr) observer_->AfterStep(scenario);
}

double LearnedPolicy::recovery_share() const {
  const double total = static_cast<double>(recovery_steps_ + evolution_steps_);
  return total > 0 ? recovery_steps_ / total : 0.0;
}

double LearnedPolicy::evolution_share() const {
  const double total = static_cast<double>(recovery_steps_ + evolution_steps_);
  return total > 0 ? evolution_steps_ / total : 0.0;
}

proto::SimSummary RunSummaryHeader(const RunPolicy& run, uint64_t seed) {
  const sim::ScenarioSpec& spec = run.scenario().spec();
  proto::SimSummary summary;
  summary.set_scenario(spec.name);
  summary.set_policy(run.checkpoint.config().algorithm().algo());
  summary.set_robots(spec.num_robots);
  summary.set_seed(seed);
  return summary;
}

void FillEvalDetails(const RunPolicy& run, const LearnedPolicy& policy,
                     proto::SimSummary* summary) {
  proto::EvalDetails* details = summary->mutable_eval();
  details->set_run(run.run);
  details->set_checkpoint(run.best ? "best.pb" : "checkpoint.pb");
  details->set_checkpoint_env_steps(run.checkpoint.env_steps());
  details->set_trained_robots(run.trained_robots());
  details->set_evolution_tier_share(policy.evolution_share());
  if (run.loaded.algorithm->uses_unsafe_store()) {
    details->set_recovery_tier_share(policy.recovery_share());
  }
}

absl::StatusOr<HeldoutResult> EvaluateRunHeldout(const std::string& run, int episodes,
                                                 uint64_t seed) {
  auto loaded = LoadRunPolicy(run, /*best=*/false);
  if (!loaded.ok()) return loaded.status();
  RunPolicy& p = *loaded;
  LearnedPolicy policy(*p.loaded.algorithm, p.acting.get());
  HeldoutResult r;
  r.summary = RunSummaryHeader(p, seed);
  if (absl::Status s = RunEpisodes(*p.loaded.scenario, policy, seed, episodes, /*render=*/"",
                                   /*title=*/"", /*quiet=*/true, &r.summary);
      !s.ok()) {
    return s;
  }
  FillEvalDetails(p, policy, &r.summary);
  r.checkpoint_env_steps = p.checkpoint.env_steps();
  r.mean_success_steps = MeanSuccessSteps(r.summary);
  r.has_recovery_tier = p.loaded.algorithm->uses_unsafe_store();
  r.recovery = policy.recovery();
  return r;
}

absl::StatusOr<HeldoutResult> EvaluateScriptedHeldout(const std::string& scenario, int robots,
                                                      int episodes, uint64_t seed) {
  auto made = sim::MakeScenario(scenario, {.num_robots = robots});
  if (!made.ok()) return made.status();
  const sim::ScenarioSpec& spec = (*made)->spec();
  sim::HandPolicy policy(sim::PolicyKind::kScripted);
  HeldoutResult r;
  r.summary.set_scenario(spec.name);
  r.summary.set_policy("scripted");
  r.summary.set_robots(spec.num_robots);
  r.summary.set_seed(seed);
  if (absl::Status s = RunEpisodes(**made, policy, seed, episodes, /*render=*/"", /*title=*/"",
                                   /*quiet=*/true, &r.summary);
      !s.ok()) {
    return s;
  }
  r.mean_success_steps = MeanSuccessSteps(r.summary);
  return r;
}

std::string HeldoutJson(const HeldoutResult& r) {
  // Written by hand to keep the keys in this order; the summary is protobuf's JSON of it.
  auto number = [](double v) {
    return std::isfinite(v) ? absl::StrFormat("%.17g", v) : std::string("null");
  };
  std::string out = absl::StrFormat(
      "{\n \"checkpointEnvSteps\": %d,\n \"episodes\": %d,\n \"seed\": %d,\n "
      "\"meanSuccessSteps\": %s,\n \"recovery\": ",
      r.checkpoint_env_steps, r.summary.episodes(), r.summary.seed(), number(r.mean_success_steps));
  if (r.has_recovery_tier) {
    const trainer::RecoverySummary& n = r.recovery;
    absl::StrAppend(&out, "{\"spells\": ", n.spells, ", \"recovered\": ", n.recovered,
                    ", \"mean\": ", number(n.mean), ", \"p95\": ", number(n.p95),
                    ", \"max\": ", number(n.max),
                    ", \"neverRecoveredShare\": ", number(n.never_recovered_share), "}");
  } else {
    out += "null";
  }
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  std::string summary;
  (void)google::protobuf::util::MessageToJsonString(r.summary, &summary, options);
  absl::StrAppend(&out, ",\n \"summary\": ", absl::StripTrailingAsciiWhitespace(summary), "\n}\n");
  return out;
}

absl::StatusOr<HeldoutResult> ParseHeldoutJson(const std::string& text) {
  proto::HeldoutFile file;
  if (const auto s = google::protobuf::util::JsonStringToMessage(text, &file); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("not a held-out evaluation: ", std::string(s.message())));
  }
  if (!file.has_checkpoint_env_steps() || !file.has_summary()) {
    return absl::InvalidArgumentError("it lacks checkpointEnvSteps or summary");
  }
  HeldoutResult r;
  r.summary = file.summary();
  r.checkpoint_env_steps = file.checkpoint_env_steps();
  r.mean_success_steps = OrNan(file.mean_success_steps(), file.has_mean_success_steps());
  if (file.has_recovery()) {
    const proto::HeldoutFile::Recovery& g = file.recovery();
    r.has_recovery_tier = true;
    r.recovery.spells = g.spells();
    r.recovery.recovered = g.recovered();
    r.recovery.mean = OrNan(g.mean(), g.has_mean());
    r.recovery.p95 = OrNan(g.p95(), g.has_p95());
    r.recovery.max = OrNan(g.max(), g.has_max());
    r.recovery.never_recovered_share =
        OrNan(g.never_recovered_share(), g.has_never_recovered_share());
  }
  return r;
}

}  // namespace ubsrl::tool

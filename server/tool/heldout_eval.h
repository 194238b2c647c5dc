// Deterministic episodes (no exploration noise) of a trained run's policy, or of a scenario's
// scripted policy, on episode seeds of the caller's choice: what `ubsrl eval` plays, and the
// held-out evaluation `ubsrl compare` stores beside each run (heldout.json). Episode k uses
// seed + k (sim::RunEpisode), not the training evaluations' EvalEpisodeSeed stream, so seeds
// such as 1001.. are episodes the run never evaluated on. Not thread-safe.
#ifndef UBSRL_SERVER_TOOL_HELDOUT_EVAL_H_
#define UBSRL_SERVER_TOOL_HELDOUT_EVAL_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/algo/algorithm.h"
#include "common/policy/policy.h"
#include "common/rng.h"
#include "server/trainer/checkpoint_policy.h"
#include "server/trainer/recovery_stats.h"
#include "sim/rollout.h"
#include "ubsrl/checkpoint.pb.h"
#include "ubsrl/scenario.pb.h"

namespace ubsrl::tool {

// A run's checkpointed policy, ready to play.
struct RunPolicy {
  std::string run;    // the run directory
  bool best = false;  // best.pb rather than checkpoint.pb
  std::string file;   // the checkpoint file read
  proto::Checkpoint checkpoint;
  trainer::CheckpointPolicy loaded;        // its scenario and algorithm
  std::unique_ptr<policy::Policy> acting;  // the algorithm's acting networks, for scenario()
  // With another robot count than training's: the scenario at that count (else null).
  std::unique_ptr<sim::Scenario> other_robots;

  // The scenario to play: the training's, or other_robots.
  sim::Scenario& scenario() const { return other_robots ? *other_robots : *loaded.scenario; }
  int trained_robots() const { return loaded.scenario->spec().num_robots; }
  // Whether the algorithm's critics fit scenario(): they take the global state of the
  // training's robot count.
  bool critics_fit() const { return other_robots == nullptr; }
};

// Reads `run`/checkpoint.pb (best.pb with `best`) and rebuilds its policy. Every error is
// the user's (`ubsrl eval` exits 2 on it) and its message is the one line to print:
// "--run: '<run>' is not a run directory ...", the checkpoint's read error (with a hint why a
// best.pb is missing), or "<file>: <why the saved state does not load>".
// `robots` > 0 and other than training's: the policy acts in the scenario with that many
// robots, robot i with the networks of trained robot i mod (trained count) (the robots of a
// scenario are interchangeable; the paper's scalability test, formation at 5 robots).
// "--robots: ..." when the scenario does not take that count or its observation differs
// from the training's at it.
absl::StatusOr<RunPolicy> LoadRunPolicy(const std::string& run, bool best, int robots = 0);

// Watches a learned policy's steps (`ubsrl eval --critic` and `--trace`).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void BeginEpisode(uint64_t seed) = 0;
  // Before the step, once the policy chose every robot's `actions` with `tiers`.
  virtual void BeforeStep(const sim::Scenario& scenario, std::span<const float> actions,
                          std::span<const algo::Tier> tiers) = 0;
  // After the step, with its rewards, costs and outcome readable.
  virtual void AfterStep(const sim::Scenario& scenario) = 0;
};

// A learned policy as an ActionSource: `policy` (made from `algorithm`'s ExportPolicy())
// acts deterministically, every robot with the tier its trigger selects. Counts the
// robot-steps of each tier and the danger spells of the episodes played (RecoveryStats with
// the algorithm's trigger threshold m: steps from e_i >= m back to e_i < m). Acts for
// policy->dims().robots robots (which may differ from the algorithm's, LoadRunPolicy).
class LearnedPolicy final : public sim::ActionSource {
 public:
  LearnedPolicy(const algo::Algorithm& algorithm, policy::Policy* policy,
                StepObserver* observer = nullptr);
  void BeginEpisode(uint64_t seed) override;
  void Act(sim::Scenario& scenario, std::span<float> actions) override;
  void AfterStep(const sim::Scenario& scenario) override;

  double recovery_share() const;
  double evolution_share() const;
  trainer::RecoverySummary recovery() const { return recovery_.Summarize(); }

 private:
  policy::Policy* policy_;
  StepObserver* observer_;
  std::vector<algo::Tier> tiers_;
  Rng rng_;
  trainer::RecoveryStats recovery_;
  bool episode_start_ = false;  // the next Act() is the episode's first
  int64_t recovery_steps_ = 0, evolution_steps_ = 0;
};

// The summary's scenario, policy name, robots and seed for `ubsrl eval` of `run`.
proto::SimSummary RunSummaryHeader(const RunPolicy& run, uint64_t seed);
// The eval details `ubsrl eval --json` prints after the episodes of `policy`.
void FillEvalDetails(const RunPolicy& run, const LearnedPolicy& policy, proto::SimSummary* summary);

// One held-out evaluation.
struct HeldoutResult {
  // What `ubsrl eval --json` (a run) or `ubsrl sim --json --policy scripted` prints.
  proto::SimSummary summary;
  int64_t checkpoint_env_steps = 0;  // the evaluated checkpoint's env step (0: scripted)
  double mean_success_steps = 0;     // MeanSuccessSteps(summary); NaN when none succeeded
  bool has_recovery_tier = false;    // the algorithm has one (recovery below is meaningful)
  trainer::RecoverySummary recovery;
};

// `ubsrl eval --run RUN --episodes N --seed S` (the final checkpoint), without printing.
// Errors as LoadRunPolicy's.
absl::StatusOr<HeldoutResult> EvaluateRunHeldout(const std::string& run, int episodes,
                                                 uint64_t seed);
// `ubsrl sim --scenario NAME --robots R --policy scripted --episodes N --seed S`, without
// printing. InvalidArgument for an unknown scenario or robot count.
absl::StatusOr<HeldoutResult> EvaluateScriptedHeldout(const std::string& scenario, int robots,
                                                      int episodes, uint64_t seed);

// heldout.json: a JSON object with "checkpointEnvSteps", "episodes", "seed",
// "meanSuccessSteps" (null for NaN), "recovery" (spells, recovered, mean, p95, max,
// neverRecoveredShare; null without a recovery tier) and "summary" (the SimSummary's
// canonical JSON, every field written). Parse reads it back; InvalidArgument on anything else.
std::string HeldoutJson(const HeldoutResult& result);
absl::StatusOr<HeldoutResult> ParseHeldoutJson(const std::string& text);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_HELDOUT_EVAL_H_

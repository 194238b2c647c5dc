// The learning side of a training run, shared by the one-process trainer (local_trainer.h,
// which joins it to an acting loop) and the learner service (server/learner/learner.h, which
// feeds it from actor streams): the algorithm, both replay stores, the evaluator, the run
// folder's files and the schedules, all counted in env steps.
//
//   Insert()       one joint transition (a packed row, common/algo/transition.h) = one env
//                  step; routed to U_D when the algorithm's RouteToUnsafe() says so (from the
//                  row's trigger columns), else to U_S.
//   EndEpisode()   a training episode ended: the Lagrangian baselines' multipliers
//                  (OnEpisodeEnd with per-robot costs), a row of episodes.csv, the progress
//                  window.
//                  On-policy algorithms (ppo_lag, cpo): into the rollout buffer instead.
//   UpdateRound()  updates_per_round rounds of one step on U_S and one on U_D (each once its
//                  store holds a batch); beta annealed from beta0 to 1 between update_after and
//                  steps. Who decides when a round is due: the caller (the local trainer every
//                  update_every env steps from update_after; the learner through its rate
//                  limiter, which keeps the same ratio). On-policy: the update of the full
//                  rollout (Algorithm::UpdateOnPolicy), which then starts again empty; a
//                  no-op before it is full.
//   AfterSteps()   an evaluation (eval.csv, best.pb) each time env steps reach a multiple of
//                  eval_every, a checkpoint at each multiple of checkpoint_every — each at
//                  most once per multiple, also when a batch of many steps jumps over one.
//   Finish()       the final evaluation (a completed run) and checkpoint.
// Evaluations run the acting policy (common/policy/policy.h) synced from the algorithm, on
// a scenario instance of their own. Checkpoints hold the config, the algorithm's whole state
// and the counters; a resumed loop continues from them (replay stores refill: they are not
// checkpointed). The random stream of learning is re-seeded at each checkpoint from itself;
// `on_reseed` lets an acting loop in the same process do the same with its own stream.
// Allocation: none per Insert/EndEpisode beyond CSV formatting (buffers sized in Create()).
// Not thread-safe: one owner thread.
#ifndef UBSRL_SERVER_TRAINER_LEARNING_LOOP_H_
#define UBSRL_SERVER_TRAINER_LEARNING_LOOP_H_

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/algo/algorithm.h"
#include "common/algo/transition.h"
#include "common/check.h"
#include "common/policy/policy.h"
#include "common/rng.h"
#include "server/trainer/best_eval.h"
#include "server/trainer/csv_log.h"
#include "server/trainer/evaluator.h"
#include "server/trainer/progress.h"
#include "server/trainer/rollout_buffer.h"
#include "server/trainer/run_dir.h"
#include "server/trainer/store_learner.h"
#include "sim/scenario.h"
#include "ubsrl/checkpoint.pb.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::trainer {

struct LearningOptions {
  std::string out_dir;
  bool resume = false;
  // Progress lines go here (nullptr: none), in the terminal format when it is a TTY.
  std::FILE* progress = stderr;
  // Called with the run's stream seed at start (the config's seed, or the checkpoint's on
  // resume) and each time a checkpoint re-draws it.
  std::function<void(uint64_t)> on_reseed;
  // Written into every checkpoint (the learner service's; empty for a local run).
  std::string experiment_id;
  // The parameter version a checkpoint records, asked at each checkpoint (nullptr: 0).
  std::function<uint64_t()> parameter_version;
};

// One finished training episode, as the acting side saw it.
struct EpisodeRecord {
  double episode_return = 0.0;  // summed over robots and steps
  double episode_cost = 0.0;
  int steps = 0;
  sim::Outcome outcome = sim::Outcome::kTimeout;
  std::span<const double> robot_costs;  // one per robot
  double wall_seconds = 0.0;
  // False: logged and counted, but not passed to the algorithm (Algorithm::OnEpisodeEnd): an
  // on-policy learner's episode acted with an older policy than its rollout's.
  bool learn = true;
};

struct TrainResult {
  int64_t env_steps = 0;           // total, including steps before a resume
  int64_t episodes = 0;            // completed training episodes, total
  int64_t safe_updates = 0;        // gradient steps of this process on U_S
  int64_t unsafe_updates = 0;      // and on U_D
  int64_t rollout_updates = 0;     // on-policy algorithms: rollouts learned from
  int64_t unsafe_transitions = 0;  // of this process's transitions, those routed to U_D
  bool stopped = false;            // ended early by a stop request
  double seconds = 0.0;            // wall time of the run in this process
  std::optional<EvalResult> last_eval;
  std::optional<BestEval> best;  // best.pb's evaluation, including one from before a resume
};

class LearningLoop {
 public:
  // Validates `config` (InvalidArgument naming the field), checks its memory against the
  // machine's, prepares `options.out_dir` (PrepareRunDir), builds the algorithm, the stores and
  // the evaluator. On resume, the checkpoint must be of a run `config` may continue
  // (CheckResumable) with steps above its env step.
  static absl::StatusOr<std::unique_ptr<LearningLoop>> Create(const proto::TrainConfig& config,
                                                              const LearningOptions& options);

  absl::Status Insert(std::span<const float> row, std::optional<float> td_error = std::nullopt);
  absl::Status EndEpisode(const EpisodeRecord& episode);
  absl::Status UpdateRound();
  // Whether the local trainer's schedule has a round due now: every update_every env steps
  // from update_after, or for an on-policy algorithm when its rollout is full.
  bool RoundDue() const;
  absl::Status AfterSteps();
  // `completed`: the run reached its steps (evaluate unless the last step already was).
  absl::Status Finish(bool completed);

  // Prints the progress line when one is due (and `force`: now).
  void PrintProgress(bool force = false);
  // Ends the progress line (Finish() does).
  void EndProgress();
  // Progress::set_context: words after the step count on each progress line.
  void set_progress_context(std::string context) {
    if (progress_ != nullptr) progress_->set_context(std::move(context));
  }

  TrainResult Result(double seconds, bool stopped) const;
  // A snapshot of the acting networks (version and bookkeeping left for the caller), and a
  // copy of them into an existing policy (allocation-free).
  void ExportPolicy(proto::PolicySnapshot* snapshot) const;
  void SyncPolicy(policy::Policy* policy) const;
  // The algorithm's current training figures.
  std::vector<algo::Metric> Metrics() const;

  const proto::TrainConfig& config() const { return config_; }  // resolved
  const algo::TransitionLayout& layout() const { return layout_; }
  const algo::Algorithm& algorithm() const { return *algorithm_; }
  // The safe store; on-policy algorithms have none (CHECKed).
  const StoreLearner& safe_store() const {
    UBSRL_CHECK(safe_ != nullptr, "an on-policy run has no replay store");
    return *safe_;
  }
  const RolloutBuffer* rollout() const { return rollout_.get(); }
  const StoreLearner* unsafe_store() const { return unsafe_.get(); }
  int64_t env_steps() const { return env_steps_; }
  // The run's stream seed: the config's (or the checkpoint's on resume), re-drawn at each
  // checkpoint (the acting stream follows it through on_reseed).
  uint64_t stream_seed() const { return stream_seed_; }
  int64_t episodes() const { return episodes_; }
  int64_t update_rounds() const { return rounds_; }
  int64_t unsafe_transitions() const { return unsafe_transitions_; }
  const std::optional<EvalResult>& last_eval() const { return last_eval_; }
  int64_t last_eval_step() const { return last_eval_step_; }
  const std::optional<BestEval>& best() const { return best_; }
  // The checkpoint this loop resumed from ("" for a new run) and its env step.
  const std::string& resumed_from() const { return resumed_from_; }
  int64_t resumed_env_steps() const { return resumed_env_steps_; }
  // On resume, env steps the run before had logged (episodes.csv, eval.csv) past the
  // checkpoint, which this run trains again: a lower bound of what a crash lost, since the
  // steps after its last logged episode end are not on record. 0 for a new run or a clean stop.
  int64_t resumed_env_steps_lost() const { return resumed_env_steps_lost_; }
  // The resumed checkpoint's experiment id and parameter version ("" and 0 for a new run).
  const std::string& resumed_experiment_id() const { return resumed_experiment_id_; }
  uint64_t resumed_parameter_version() const { return resumed_parameter_version_; }
  // The experiment id checkpoints record: the options', or on resume the checkpoint's.
  const std::string& experiment_id() const { return options_.experiment_id; }

 private:
  LearningLoop(const proto::TrainConfig& config, const LearningOptions& options,
               std::unique_ptr<algo::Algorithm> algorithm);

  absl::Status Init(const proto::Checkpoint* checkpoint);
  void Reseed(uint64_t seed);
  absl::Status Evaluate();
  // The run as it stands: config, algorithm state and counters (checkpoint.pb and best.pb).
  absl::StatusOr<proto::Checkpoint> Snapshot() const;
  absl::Status SaveCheckpoint();
  // Writes best.pb when `r` improves the run's best (ImprovesBest); returns whether it did.
  absl::StatusOr<bool> SaveBestIfBetter(const EvalResult& r);

  proto::TrainConfig config_;
  LearningOptions options_;
  RunDir dir_;
  std::unique_ptr<algo::Algorithm> algorithm_;
  algo::TransitionLayout layout_;
  // With checkpoint_replay: the stores beside the checkpoint (step-stamped files), loaded on
  // resume; files of older checkpoints are removed once a newer checkpoint names its own.
  absl::Status SaveReplay(proto::Checkpoint* checkpoint);
  absl::Status LoadReplay(const proto::Checkpoint& checkpoint);
  void RemoveStaleReplay(const proto::Checkpoint& current);

  std::unique_ptr<StoreLearner> safe_, unsafe_;  // null safe_: on-policy (rollout_ instead)
  std::unique_ptr<RolloutBuffer> rollout_;
  std::unique_ptr<policy::Policy> eval_policy_;  // synced before each evaluation
  std::unique_ptr<Evaluator> evaluator_;
  std::unique_ptr<CsvLog> episodes_log_, eval_log_;
  std::unique_ptr<Progress> progress_;
  std::vector<std::string> metric_columns_;
  std::vector<algo::Metric> metrics_;

  Rng learn_rng_;
  uint64_t stream_seed_ = 0;
  int64_t env_steps_ = 0, episodes_ = 0, unsafe_transitions_ = 0, rounds_ = 0;
  int64_t last_eval_step_ = -1, last_checkpoint_step_ = -1;
  int64_t next_eval_step_ = 0, next_checkpoint_step_ = 0;
  std::optional<EvalResult> last_eval_;
  std::optional<BestEval> best_;
  std::string resumed_from_, resumed_experiment_id_;
  int64_t resumed_env_steps_ = 0;
  int64_t resumed_env_steps_lost_ = 0;
  uint64_t resumed_parameter_version_ = 0;
  // RouteToUnsafe's inputs, views into the row being inserted.
  std::vector<float> triggers_, next_triggers_;
};

// The sim::Outcome named `name` ("success", "risk", "timeout"); nullopt for another.
std::optional<sim::Outcome> OutcomeNamed(std::string_view name);

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_LEARNING_LOOP_H_

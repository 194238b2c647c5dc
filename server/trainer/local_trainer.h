// The one-process trainer (`ubsrl train --local`): env stepping and learning in one thread,
// the same per-store loop the learner service runs (StoreLearner).
//
// Per env step: actions from Algorithm::Act with exploration (uniform random actions for the
// first start_steps steps, robots in danger, e_i >= m, marked as recovery tier when the
// algorithm has one), step, pack the transition, route it with RouteToUnsafe to U_D or U_S,
// insert. Learning `done` is set when the episode ended in success or risk before the horizon;
// an episode reaching max_steps is truncated, whatever its outcome label (circle labels every
// episode at the horizon), so its last step still bootstraps. At an episode end:
// OnEpisodeEnd(per-robot costs), a row of episodes.csv, and a reset with the next
// TrainEpisodeSeed.
// Updates: from update_after on, every update_every env steps, updates_per_round rounds of one
// TrainStep on U_S and one on U_D (each only once its store holds a batch); beta is annealed
// from beta0 to 1 between update_after and steps.
// Every eval_every steps and at the end of a completed run: an Evaluator run (eval.csv, unless
// eval_episodes is 0). Every checkpoint_every steps and at the end (also when stopped by
// SIGINT/SIGTERM): checkpoint.pb. After an evaluation whose mean cost is within the budget
// (algorithm.cost_limit per robot, so cost_limit x robots for the summed cost) and whose
// mean return beats every earlier such evaluation of the run (ImprovesBest, best_eval.h):
// best.pb, that policy (`ubsrl eval --best` runs it).
// Resume: networks, optimizers, multipliers and counters come from the checkpoint, the best
// return so far from best.pb (kept even if it came after the checkpoint); the replay
// stores are not checkpointed and refill from the resumed policy (updates wait until a store
// holds a batch again); the episode in progress at the checkpoint is dropped, and rows the
// crashed run logged after its checkpoint are removed from the CSV files.
// Allocation: none per env step beyond the algorithm's own (buffers are sized in Create()).
// Not thread-safe.
#ifndef UBSRL_SERVER_TRAINER_LOCAL_TRAINER_H_
#define UBSRL_SERVER_TRAINER_LOCAL_TRAINER_H_

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/algo/algorithm.h"
#include "common/algo/transition.h"
#include "common/rng.h"
#include "server/trainer/best_eval.h"
#include "server/trainer/csv_log.h"
#include "server/trainer/evaluator.h"
#include "server/trainer/progress.h"
#include "server/trainer/run_dir.h"
#include "server/trainer/store_learner.h"
#include "sim/scenario.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::trainer {

struct LocalTrainerOptions {
  std::string out_dir;
  bool resume = false;
  // Progress lines go here (nullptr: none), in the terminal format when it is a TTY.
  std::FILE* progress = stderr;
  // Whether Run() turns SIGINT/SIGTERM into a clean stop (StopSignalScope). RequestStop()
  // stops the loop either way.
  bool handle_signals = true;
};

struct TrainResult {
  int64_t env_steps = 0;           // total, including steps before a resume
  int64_t episodes = 0;            // completed training episodes, total
  int64_t safe_updates = 0;        // gradient steps of this process on U_S
  int64_t unsafe_updates = 0;      // and on U_D
  int64_t unsafe_transitions = 0;  // of this process's transitions, those routed to U_D
  bool stopped = false;            // ended early by a stop request
  double seconds = 0.0;            // wall time of Run()
  std::optional<EvalResult> last_eval;
  std::optional<BestEval> best;  // best.pb's evaluation, including one from before a resume
};

class LocalTrainer {
 public:
  // Validates `config` (InvalidArgument naming the field), builds the scenario, the
  // algorithm and the stores, and prepares `options.out_dir` (see PrepareRunDir). On resume,
  // the checkpoint must be of a run `config` may continue (CheckResumable).
  static absl::StatusOr<std::unique_ptr<LocalTrainer>> Create(const proto::TrainConfig& config,
                                                              const LocalTrainerOptions& options);

  // Trains until `steps` env steps in total or a stop request; writes the final checkpoint.
  // Errors are I/O failures or a store refusing data (e.g. non-finite TD errors).
  absl::StatusOr<TrainResult> Run();

  const proto::TrainConfig& config() const { return config_; }  // resolved
  const algo::Algorithm& algorithm() const { return *algorithm_; }

 private:
  LocalTrainer(const proto::TrainConfig& config, const LocalTrainerOptions& options,
               std::unique_ptr<sim::Scenario> env, std::unique_ptr<algo::Algorithm> algorithm);

  absl::Status Init(const proto::Checkpoint* checkpoint);
  void ReseedStreams(uint64_t seed);
  void StartEpisode();
  absl::Status EndEpisode();
  absl::Status EnvStep();
  absl::Status UpdateRound();
  absl::Status Evaluate();
  // The run as it stands: config, algorithm state and counters (checkpoint.pb and best.pb).
  absl::StatusOr<proto::Checkpoint> Snapshot() const;
  absl::Status SaveCheckpoint();
  // Writes best.pb when `r` improves the run's best (ImprovesBest); returns whether it did.
  absl::StatusOr<bool> SaveBestIfBetter(const EvalResult& r);
  void CopyCurrentState();
  void PrintProgress();

  proto::TrainConfig config_;
  LocalTrainerOptions options_;
  RunDir dir_;
  std::unique_ptr<sim::Scenario> env_;
  std::unique_ptr<algo::Algorithm> algorithm_;
  algo::TransitionLayout layout_;
  bool tiers_from_triggers_;  // random warm-up actions still mark robots in danger
  double threshold_;
  std::unique_ptr<StoreLearner> safe_, unsafe_;
  std::unique_ptr<Evaluator> evaluator_;
  std::unique_ptr<CsvLog> episodes_log_, eval_log_;
  std::unique_ptr<Progress> progress_;
  std::vector<std::string> metric_columns_;
  std::vector<algo::Metric> metrics_;

  Rng act_rng_, learn_rng_;
  int64_t env_steps_ = 0, episodes_ = 0, unsafe_transitions_ = 0;
  int64_t last_eval_step_ = -1, last_checkpoint_step_ = -1;
  std::optional<EvalResult> last_eval_;
  std::optional<BestEval> best_;

  // The current state, copied before each Step() (the env's spans change on Step()).
  std::vector<float> obs_, state_, triggers_, actions_, row_;
  std::vector<algo::Tier> tiers_;
  std::vector<double> robot_costs_;
  double episode_return_ = 0.0, episode_cost_ = 0.0;
  Progress::Clock::time_point episode_start_;
};

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_LOCAL_TRAINER_H_

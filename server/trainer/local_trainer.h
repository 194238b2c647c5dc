// The one-process trainer (`ubsrl train --local`): an acting loop joined to the learning loop
// the learner service runs (learning_loop.h), in one thread.
//
// Acting goes through a policy::Policy made from the algorithm's ExportPolicy() at start-up
// and synced (SyncPolicy) after every round of updates, so it acts as Algorithm::Act would.
// Per env step: actions from that policy with exploration (uniform random actions for the
// first start_steps steps, robots in danger, e_i >= m, marked as recovery tier when the
// algorithm has one), step, pack the transition and hand it to the learning loop (which
// routes it to U_D or U_S). Learning `done` is set when the episode ended in success or risk
// before the horizon; an episode reaching max_steps is truncated, whatever its outcome label
// (circle labels every episode at the horizon), so its last step still bootstraps. At an
// episode end: the learning loop's EndEpisode, and a reset with the next TrainEpisodeSeed
// (actor index 0).
// Updates: from update_after on, every update_every env steps, one UpdateRound of the loop.
// Evaluations, checkpoints, best.pb and resume: the learning loop's (learning_loop.h).
// Allocation: none per env step beyond the algorithm's own (buffers are sized in Create()).
// Not thread-safe.
#ifndef UBSRL_SERVER_TRAINER_LOCAL_TRAINER_H_
#define UBSRL_SERVER_TRAINER_LOCAL_TRAINER_H_

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/algo/transition.h"
#include "common/policy/policy.h"
#include "common/rng.h"
#include "server/trainer/learning_loop.h"
#include "server/trainer/progress.h"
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
  // When set, Run() stores the run's env steps here after every step (relaxed), for a watcher
  // on another thread (`ubsrl compare --jobs`).
  std::atomic<int64_t>* env_steps = nullptr;
};

class LocalTrainer {
 public:
  // Validates `config` (InvalidArgument naming the field), builds the scenario and the
  // learning loop (LearningLoop::Create: algorithm, stores, run folder; on resume the
  // checkpoint must be of a run `config` may continue).
  static absl::StatusOr<std::unique_ptr<LocalTrainer>> Create(const proto::TrainConfig& config,
                                                              const LocalTrainerOptions& options);

  // Trains until `steps` env steps in total or a stop request; writes the final checkpoint.
  // Errors are I/O failures or a store refusing data (e.g. non-finite TD errors).
  absl::StatusOr<TrainResult> Run();

  const proto::TrainConfig& config() const { return loop_->config(); }  // resolved
  const algo::Algorithm& algorithm() const { return loop_->algorithm(); }
  const LearningLoop& loop() const { return *loop_; }

 private:
  LocalTrainer(const LocalTrainerOptions& options, std::unique_ptr<sim::Scenario> env);

  void StartEpisode();
  absl::Status EndEpisode();
  absl::Status EnvStep();
  void CopyCurrentState();

  LocalTrainerOptions options_;
  std::unique_ptr<sim::Scenario> env_;
  std::unique_ptr<LearningLoop> loop_;
  std::unique_ptr<policy::Policy> policy_;  // the algorithm's actors, as of the last sync
  const algo::TransitionLayout* layout_ = nullptr;
  bool tiers_from_triggers_ = false;  // random warm-up actions still mark robots in danger
  double threshold_ = 0;
  Rng act_rng_;

  // The current state, copied before each Step() (the env's spans change on Step()).
  std::vector<float> obs_, state_, triggers_, actions_, row_;
  std::vector<algo::Tier> tiers_;
  std::vector<double> robot_costs_;
  double episode_return_ = 0.0, episode_cost_ = 0.0;
  Progress::Clock::time_point episode_start_;
};

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_LOCAL_TRAINER_H_

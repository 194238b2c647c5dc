// The learner process's core (docs/design.md §3): the learning loop of `ubsrl train --local`
// (server/trainer/learning_loop.h: the algorithm, U_S and U_D, evaluation, checkpoints, the
// run folder) fed from actor streams instead of an env in the same thread.
//
// Threads: the gRPC reactors (learner_service.h) push accepted batches onto a bounded
// lock-free MPSC queue (common/concurrency/bounded_mpsc_queue.h). Run() is the one learner
// thread: the single owner of both stores and the algorithm. Each turn of its loop
//   - takes one batch when the rate limiter allows (rows into U_S / U_D by the algorithm's
//     routing rule, with the actor's priorities if it sent any; its episode ends into the
//     multipliers and episodes.csv) and resumes streams parked on a full queue;
//   - runs one update round when one is due (rate_limiter.h: the local trainer's ratio);
//   - every `snapshot_every_rounds` rounds publishes a parameter snapshot (serialized once,
//     pushed down every stream);
//   - on-policy algorithms (ppo_lag, cpo) instead take every batch, keep the rows acted with
//     the current version in the rollout (the others are counted stale), and learn from a
//     full rollout at once, publishing it as the next version (no rate limiter);
//   - evaluates and checkpoints on the local trainer's schedule (AfterSteps);
//   - when there is nothing to do, sleeps on the queue (no spinning).
// It stops at the step budget, or when StopRequested() (SIGINT/SIGTERM): then it tells the
// actors (Shutdown), writes its checkpoint and returns.
// Status (FillStatus) never waits for the learner thread: it reads atomics and a board the
// learner thread refreshes about every 100 ms.
#ifndef UBSRL_SERVER_LEARNER_LEARNER_H_
#define UBSRL_SERVER_LEARNER_LEARNER_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "common/concurrency/bounded_mpsc_queue.h"
#include "common/concurrency/mutex.h"
#include "server/learner/ingest_counters.h"
#include "server/learner/learner_service.h"
#include "server/learner/rate_limiter.h"
#include "server/trainer/learning_loop.h"

namespace ubsrl::learner {

struct LearnerOptions {
  std::string out_dir;
  bool resume = false;
  std::FILE* progress = stderr;
  int queue_batches = 16;          // ingest queue capacity, in batches
  int64_t tolerance_rounds = 256;  // rate limiter slack, in update rounds
  int snapshot_every_rounds = 20;  // P: update rounds between parameter snapshots
  BatchLimits limits;
  // One actor of one env, told so in the Experiment: it waits after each step at which the
  // policy changes for that step's snapshot (common/algo/update_schedule.h), so with
  // snapshot_every_rounds 1 and tolerance_rounds 0 the run is the local trainer's.
  bool lockstep = false;
  // Called on the learner thread when training ends (budget, stop request or failure),
  // before the actors are told and the checkpoint is written: e.g. health to NOT_SERVING.
  std::function<void()> on_stopping;
};

class Learner final : public LearnerCore {
 public:
  // The learning loop (LearningLoop::Create: validation, run folder, resume) and the
  // experiment actors will be told. On resume the experiment id and parameter version come
  // from the checkpoint.
  static absl::StatusOr<std::unique_ptr<Learner>> Create(const proto::TrainConfig& config,
                                                         const LearnerOptions& options);

  // The service that fronts this learner; set before Run().
  void set_service(LearnerService* service) { service_ = service; }
  IngestCounters* counters() { return &counters_; }

  // The learner thread's loop (see above). Publishes the first snapshot, then runs until
  // the budget or a stop request; writes the final checkpoint.
  absl::StatusOr<trainer::TrainResult> Run();

  // LearnerCore
  const v1::Experiment& experiment() const override { return experiment_; }
  const algo::TransitionLayout& layout() const override { return loop_->layout(); }
  bool TryEnqueue(std::unique_ptr<IngestItem>& item) override;
  void FillStatus(v1::LearnerStatus* status) override;

 private:
  Learner(const LearnerOptions& options, std::unique_ptr<trainer::LearningLoop> loop,
          std::shared_ptr<std::atomic<uint64_t>> version);

  absl::Status Ingest(const IngestItem& item);
  // An episode end into episodes.csv and, with `learn`, the algorithm.
  absl::Status EndEpisode(const v1::EpisodeEnd& end, bool learn);
  void Publish();
  // Lockstep, after each stored row: the round it calls for, the evaluation and checkpoint
  // schedules, then one snapshot if acting changed (an update, `updated` already, the
  // warm-up's end or a re-drawn stream seed), as the local trainer does after each step.
  absl::Status AfterLockstepRow(bool updated);
  // The last snapshot was the warm-up's (uniform random actions) and start_steps env steps
  // are in: the next snapshot tells the actors to act with the policy.
  bool WarmUpOver() const {
    return published_uniform_ && loop_->env_steps() >= loop_->config().start_steps();
  }
  void RefreshBoard(const char* state);

  LearnerOptions options_;
  std::unique_ptr<trainer::LearningLoop> loop_;
  // The published version, as checkpoints record it (read by the loop at a checkpoint).
  std::shared_ptr<std::atomic<uint64_t>> checkpoint_version_;
  v1::Experiment experiment_;
  RateLimiter rate_;
  concurrency::BoundedMpscQueue<std::unique_ptr<IngestItem>> queue_;
  IngestCounters counters_;
  LearnerService* service_ = nullptr;
  std::chrono::steady_clock::time_point started_;

  // Learner-thread state.
  uint64_t version_ = 0;
  bool published_uniform_ = true;
  int64_t rounds_at_publish_ = 0;
  uint64_t published_seed_ = 0;  // the stream seed of the last snapshot
  double learner_wait_ = 0, actors_wait_ = 0;
  std::vector<double> robot_costs_;
  std::vector<float> aligned_;  // a batch's rows when its bytes are not float-aligned
  std::chrono::steady_clock::time_point next_board_;

  // What status reads of the learner thread's state, refreshed by RefreshBoard().
  mutable Mutex board_mu_;
  v1::LearnerStatus board_ ABSL_GUARDED_BY(board_mu_);
  struct Rates {
    double time = 0;
    int64_t safe_inserted = 0, safe_sampled = 0, unsafe_inserted = 0, unsafe_sampled = 0;
  } rates_ ABSL_GUARDED_BY(board_mu_);
};

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_LEARNER_H_

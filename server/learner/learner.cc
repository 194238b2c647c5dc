#include "server/learner/learner.h"

#include <cstring>
#include <random>
#include <utility>

#include "absl/strings/str_format.h"
#include "common/algo/config_validation.h"
#include "common/cli/cli_app.h"
#include "common/status.h"
#include "common/stop_signal.h"

namespace ubsrl::learner {
namespace {

using Clock = std::chrono::steady_clock;

std::string NewExperimentId(const proto::TrainConfig& config) {
  std::random_device device;
  const uint64_t bits = (static_cast<uint64_t>(device()) << 32) ^ device();
  return absl::StrFormat("%s-%s-s%d-%016x", config.scenario(), config.algorithm().algo(),
                         config.seed(), bits);
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

void FillStore(const trainer::StoreLearner& store, int batch_size, double dt,
               int64_t* last_inserted, int64_t* last_sampled, v1::StoreStatus* out) {
  const int64_t inserted = static_cast<int64_t>(store.replay().total_inserts());
  const int64_t sampled = store.updates() * batch_size;
  out->set_size(static_cast<int64_t>(store.replay().size()));
  out->set_capacity(static_cast<int64_t>(store.replay().config().capacity));
  out->set_inserted(inserted);
  out->set_sampled(sampled);
  if (dt > 0) {
    out->set_insert_rate((inserted - *last_inserted) / dt);
    out->set_sample_rate((sampled - *last_sampled) / dt);
  }
  *last_inserted = inserted;
  *last_sampled = sampled;
}

}  // namespace

absl::StatusOr<std::unique_ptr<Learner>> Learner::Create(const proto::TrainConfig& config,
                                                         const LearnerOptions& options) {
  // The experiment id goes into every checkpoint; on resume it is the checkpoint's.
  auto version = std::make_shared<std::atomic<uint64_t>>(0);
  trainer::LearningOptions learning{.out_dir = options.out_dir,
                                    .resume = options.resume,
                                    .progress = options.progress,
                                    .on_reseed = nullptr,
                                    .experiment_id = NewExperimentId(config),
                                    .parameter_version = [version] { return version->load(); }};
  UBSRL_ASSIGN_OR_RETURN(std::unique_ptr<trainer::LearningLoop> loop,
                         trainer::LearningLoop::Create(config, learning));
  return std::unique_ptr<Learner>(new Learner(options, std::move(loop), std::move(version)));
}

Learner::Learner(const LearnerOptions& options, std::unique_ptr<trainer::LearningLoop> loop,
                 std::shared_ptr<std::atomic<uint64_t>> version)
    : options_(options),
      loop_(std::move(loop)),
      checkpoint_version_(std::move(version)),
      rate_(loop_->config().update_after(), loop_->config().update_every(),
            options.tolerance_rounds),
      queue_(static_cast<size_t>(std::max(options.queue_batches, 2))),
      started_(Clock::now()) {
  const proto::TrainConfig& c = loop_->config();
  const algo::EnvDims& d = loop_->layout().dims;
  experiment_.set_experiment_id(loop_->experiment_id());
  *experiment_.mutable_config() = c;
  experiment_.set_robots(d.robots);
  experiment_.set_obs_dim(d.obs);
  experiment_.set_state_dim(d.state);
  experiment_.set_action_dim(d.action);
  experiment_.set_transition_width(loop_->layout().width);
  experiment_.set_max_batch_transitions(options.limits.max_transitions);
  experiment_.set_lockstep(options.lockstep);
  version_ = loop_->resumed_parameter_version();
  checkpoint_version_->store(version_);
  robot_costs_.resize(d.robots);
  RefreshBoard("starting");
}

bool Learner::TryEnqueue(std::unique_ptr<IngestItem>& item) {
  if (queue_.TryPush(std::move(item))) return true;
  if (!queue_.closed()) return false;  // full: the stream parks until ResumeParked()
  // The learner has stopped taking items (Run's end): accepted, never stored, counted.
  counters_.Discarded(item->batch.count());
  item.reset();
  return true;
}

absl::Status Learner::Ingest(const IngestItem& item) {
  const v1::TransitionBatch& b = item.batch;
  const int width = b.width();
  const bool priorities = b.priorities_size() == b.count();
  std::span<const float> rows(reinterpret_cast<const float*>(b.rows().data()),
                              static_cast<size_t>(b.count()) * width);
  // The rows of a protobuf bytes field are not necessarily 4-byte aligned; copy then.
  if (reinterpret_cast<uintptr_t>(b.rows().data()) % alignof(float) != 0) {
    aligned_.resize(rows.size());  // reused: grows to the largest batch once
    std::memcpy(aligned_.data(), b.rows().data(), b.rows().size());
    rows = aligned_;
  }
  // Each episode end is fed right after the row that ended it (EpisodeEnd.row), before the
  // update that row may call for, as the local trainer feeds it. On-policy: only the current
  // version's rows join the rollout; a full rollout is learned from at once and published as
  // the next version, so the rest of a batch that filled it is stale too. The episodes that
  // end in the stale rows are logged but not learned from (PPO-Lag's J_C, CPO's episode
  // length count the current rollout's episodes only).
  const bool on_policy = loop_->rollout() != nullptr;
  int stored = 0, episode = 0;
  for (int r = 0; r < b.count(); ++r) {
    if (on_policy && b.policy_version() != version_) {
      counters_.Stale(b.count() - r);
      break;
    }
    std::optional<float> td;
    if (priorities) td = b.priorities(r);
    UBSRL_RETURN_IF_ERROR(loop_->Insert(rows.subspan(static_cast<size_t>(r) * width, width), td));
    ++stored;
    for (; episode < b.episodes_size() && b.episodes(episode).row() == r; ++episode) {
      UBSRL_RETURN_IF_ERROR(EndEpisode(b.episodes(episode), /*learn=*/true));
    }
    const bool update = on_policy && loop_->RoundDue();
    if (update) UBSRL_RETURN_IF_ERROR(loop_->UpdateRound());
    if (options_.lockstep) {
      UBSRL_RETURN_IF_ERROR(AfterLockstepRow(update));
    } else if (update) {
      ++version_;
      Publish();
    }
  }
  counters_.Stored(stored);
  for (; episode < b.episodes_size(); ++episode) {
    UBSRL_RETURN_IF_ERROR(EndEpisode(b.episodes(episode), /*learn=*/false));
  }
  return absl::OkStatus();
}

absl::Status Learner::AfterLockstepRow(bool updated) {
  const bool on_policy = loop_->rollout() != nullptr;
  while (!on_policy && rate_.CanUpdate(loop_->env_steps(), loop_->update_rounds())) {
    UBSRL_RETURN_IF_ERROR(loop_->UpdateRound());
    updated = true;
  }
  UBSRL_RETURN_IF_ERROR(loop_->AfterSteps());
  if (updated || WarmUpOver() || loop_->stream_seed() != published_seed_) {
    ++version_;
    Publish();
  }
  return absl::OkStatus();
}

absl::Status Learner::EndEpisode(const v1::EpisodeEnd& e, bool learn) {
  for (int i = 0; i < e.robot_costs_size(); ++i) robot_costs_[i] = e.robot_costs(i);
  return loop_->EndEpisode(
      {.episode_return = e.episode_return(),
       .episode_cost = e.episode_cost(),
       .steps = e.steps(),
       .outcome = trainer::OutcomeNamed(e.outcome()).value_or(sim::Outcome::kTimeout),
       .robot_costs = robot_costs_,
       .wall_seconds = e.wall_seconds(),
       .learn = learn});
}

void Learner::Publish() {
  proto::PolicySnapshot snapshot;
  loop_->ExportPolicy(&snapshot);
  snapshot.set_version(version_);
  snapshot.set_update_rounds(loop_->update_rounds());
  snapshot.set_env_steps(loop_->env_steps());
  published_uniform_ = loop_->env_steps() < loop_->config().start_steps();
  snapshot.set_uniform_random(published_uniform_);
  published_seed_ = loop_->stream_seed();
  snapshot.set_stream_seed(published_seed_);
  auto published = std::make_shared<PublishedSnapshot>();
  published->version = version_;
  snapshot.SerializeToString(&published->bytes);
  rounds_at_publish_ = loop_->update_rounds();
  checkpoint_version_->store(version_);
  if (service_ != nullptr) service_->PublishSnapshot(std::move(published));
}

absl::StatusOr<trainer::TrainResult> Learner::Run() {
  const proto::TrainConfig& c = loop_->config();
  const Clock::time_point start = Clock::now();
  // On-policy algorithms learn when their rollout is full (Ingest), not by the rate limiter.
  const bool on_policy = loop_->rollout() != nullptr;
  Publish();
  RefreshBoard("training");
  bool failed = false, ingested = false;
  absl::Status error;
  while (loop_->env_steps() < c.steps() && !StopRequested()) {
    bool worked = false;
    const Clock::time_point turn = Clock::now();
    if (on_policy || rate_.CanIngest(loop_->env_steps(), loop_->update_rounds())) {
      if (std::optional<std::unique_ptr<IngestItem>> item = queue_.TryPop()) {
        if (absl::Status s = Ingest(**item); !s.ok()) {
          error = s;
          failed = true;
          break;
        }
        worked = true;
        ingested = !options_.lockstep;  // lockstep: the schedules ran after each row
        if (service_ != nullptr) service_->ResumeParked();
      } else if (service_ != nullptr) {
        // A stream that found the queue full may have parked after the last take's
        // ResumeParked(): with the queue empty nothing else would resume it.
        service_->ResumeParked();
      }
    }
    if (!on_policy && rate_.CanUpdate(loop_->env_steps(), loop_->update_rounds())) {
      if (absl::Status s = loop_->UpdateRound(); !s.ok()) {
        error = s;
        failed = true;
        break;
      }
      worked = true;
      if (loop_->update_rounds() - rounds_at_publish_ >= options_.snapshot_every_rounds) {
        ++version_;
        Publish();
      }
    }
    // The evaluation and checkpoint schedules after the round the new data called for, as
    // the local trainer evaluates after a step's round (in lockstep, the same policy).
    if (ingested) {
      ingested = false;
      if (absl::Status s = loop_->AfterSteps(); !s.ok()) {
        error = s;
        failed = true;
        break;
      }
    }
    if (WarmUpOver()) {
      ++version_;
      Publish();  // the warm-up is over: actors switch to the policy
    }
    const bool data_waits = !on_policy &&
                            !rate_.CanIngest(loop_->env_steps(), loop_->update_rounds()) &&
                            queue_.SizeApprox() > 0;
    if (!worked) {
      queue_.WaitForItem(std::chrono::milliseconds(10));
      const double waited = Seconds(Clock::now() - turn);
      (data_waits ? actors_wait_ : learner_wait_) += waited;
    } else if (data_waits) {
      actors_wait_ += Seconds(Clock::now() - turn);
    }
    loop_->PrintProgress();
    if (Clock::now() >= next_board_) RefreshBoard("training");
  }
  const bool stopped = loop_->env_steps() < c.steps();
  // At the budget, the rounds its last steps call for, as the local trainer takes them.
  // (On-policy, Ingest learned from every rollout that filled.)
  while (!failed && !stopped && !on_policy &&
         rate_.CanUpdate(loop_->env_steps(), loop_->update_rounds())) {
    if (absl::Status s = loop_->UpdateRound(); !s.ok()) {
      error = s;
      failed = true;
    }
  }
  // What was accepted but not stored when the learner stops is discarded, and counted: the
  // queue is closed first, so that what the reactors accept from now on (TryEnqueue, also
  // the batches of streams parked on the full queue, which BeginShutdown resumes) is counted
  // there and nothing lands in the queue after this drain.
  queue_.Close();
  while (!queue_.Drained()) {
    if (std::optional<std::unique_ptr<IngestItem>> item = queue_.TryPop()) {
      counters_.Discarded((*item)->batch.count());
    } else {
      queue_.WaitForItem(std::chrono::milliseconds(1));  // a push in flight
    }
  }
  RefreshBoard("stopping");
  if (options_.on_stopping) options_.on_stopping();
  if (service_ != nullptr) {
    service_->BeginShutdown(failed ? "training failed" : stopped ? "stop requested" : "done");
  }
  if (failed) return error;
  UBSRL_RETURN_IF_ERROR(loop_->Finish(/*completed=*/!stopped));
  RefreshBoard(stopped ? "stopped" : "done");
  return loop_->Result(Seconds(Clock::now() - start), stopped);
}

void Learner::RefreshBoard(const char* state) {
  next_board_ = Clock::now() + std::chrono::milliseconds(100);
  const proto::TrainConfig& c = loop_->config();
  v1::LearnerStatus b;
  b.set_state(state);
  b.set_env_steps(loop_->env_steps());
  b.set_env_steps_budget(c.steps());
  b.set_episodes(loop_->episodes());
  if (const trainer::RolloutBuffer* rollout = loop_->rollout(); rollout != nullptr) {
    b.set_safe_update_rounds(loop_->update_rounds());
    b.mutable_rollout()->set_size(rollout->size());
    b.mutable_rollout()->set_capacity(rollout->capacity());
    b.mutable_rollout()->set_version(version_);
  } else {
    b.set_safe_update_rounds(loop_->safe_store().updates());
  }
  if (loop_->unsafe_store() != nullptr) {
    b.set_unsafe_update_rounds(loop_->unsafe_store()->updates());
  }
  b.set_parameter_version(version_);
  v1::RateLimiterStatus* r = b.mutable_rate_limiter();
  r->set_samples_per_insert(static_cast<double>(c.algorithm().batch_size()) *
                            c.updates_per_round() / c.update_every());
  r->set_tolerance_rounds(static_cast<double>(rate_.tolerance_rounds()));
  r->set_learner_wait_seconds(learner_wait_);
  r->set_actors_wait_seconds(actors_wait_);
  if (const std::optional<trainer::EvalResult>& e = loop_->last_eval(); e.has_value()) {
    v1::EvalStatus* s = b.mutable_last_eval();
    s->set_env_steps(loop_->last_eval_step());
    s->set_episodes(e->episodes);
    s->set_success_rate(e->success_rate);
    s->set_risk_rate(e->risk_rate);
    s->set_timeout_rate(e->timeout_rate);
    s->set_mean_return(e->mean_return);
    s->set_mean_cost(e->mean_cost);
    s->set_recovery_mean(e->recovery.mean);
    s->set_recovery_p95(e->recovery.p95);
  }
  for (const algo::Metric& m : loop_->Metrics()) {
    v1::MetricValue* v = b.add_metrics();
    v->set_name(m.name);
    v->set_value(m.value);
  }
  if (!loop_->resumed_from().empty()) {
    b.set_resumed_from(loop_->resumed_from());
    b.set_env_steps_lost(loop_->resumed_env_steps_lost());
  }
  if (service_ != nullptr) {
    loop_->set_progress_context(
        absl::StrFormat("%d actor(s) v%d", service_->open_streams(), version_));
  }
  const double now = Seconds(Clock::now() - started_);
  MutexLock lock(&board_mu_);
  const double dt = now - rates_.time;
  const int batch = c.algorithm().batch_size();
  if (loop_->rollout() == nullptr) {
    FillStore(loop_->safe_store(), batch, dt, &rates_.safe_inserted, &rates_.safe_sampled,
              b.mutable_safe_store());
  }
  if (loop_->unsafe_store() != nullptr) {
    FillStore(*loop_->unsafe_store(), batch, dt, &rates_.unsafe_inserted, &rates_.unsafe_sampled,
              b.mutable_unsafe_store());
  }
  rates_.time = now;
  board_ = std::move(b);
}

void Learner::FillStatus(v1::LearnerStatus* status) {
  {
    MutexLock lock(&board_mu_);
    *status = board_;
  }
  const proto::TrainConfig& c = loop_->config();
  status->set_experiment_id(experiment_.experiment_id());
  status->set_scenario(c.scenario());
  status->set_algo(c.algorithm().algo());
  status->set_robots(experiment_.robots());
  status->set_uptime_seconds(Seconds(Clock::now() - started_));
  status->set_build_version(cli::VersionText("ubsrl"));
  status->set_out_dir(options_.out_dir);
  counters_.Fill(status->mutable_ingest());
  status->mutable_ingest()->set_queued_batches(static_cast<int64_t>(queue_.SizeApprox()));
  if (service_ != nullptr) {
    status->mutable_ingest()->set_unauthenticated_calls(service_->unauthenticated_calls());
  }
  // The version published now, not the board's (up to 100 ms old): the actors' versions are
  // read now, and a lag against an older learner version could come out negative.
  status->set_parameter_version(checkpoint_version_->load());
  if (service_ != nullptr) {
    for (v1::ActorStatus& a :
         service_->actors().Status(status->parameter_version(), UnixSeconds())) {
      *status->add_actors() = std::move(a);
    }
  }
}

}  // namespace ubsrl::learner

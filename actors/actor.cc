#include "actors/actor.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <thread>
#include <utility>

#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "actors/actor_log.h"
#include "actors/backoff.h"
#include "actors/batch_pool.h"
#include "actors/batcher.h"
#include "actors/channel.h"
#include "actors/env_batch.h"
#include "actors/handshake.h"
#include "actors/learner_link.h"
#include "actors/unacked_buffer.h"
#include "common/algo/update_schedule.h"
#include "common/cli/cli_app.h"
#include "common/policy/policy.h"
#include "common/rng.h"
#include "common/seeds.h"
#include "common/stop_signal.h"
#include "ubsrl/policy.pb.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {
namespace {

using std::chrono::milliseconds;

constexpr milliseconds kPoll{20};           // longest wait between looks at the stop flag
constexpr milliseconds kStopAckWait{2000};  // a stop waits this long for the last acks
constexpr milliseconds kCloseWait{500};     // then this long for the learner to close
// A stream that lived this long was a good connection: the next failure backs off from the
// start again (Reverb's rule), while a learner that drops every stream at once keeps the
// delays growing.
constexpr milliseconds kGoodStream{2000};

bool IdChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}

std::string HostName() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0) return "unknown-host";
  return host;
}

// Nonzero, and different for every run of the process (not derived from any seed).
uint64_t DrawStreamEpoch() {
  std::random_device device;
  uint64_t epoch = 0;
  while (epoch == 0) epoch = (static_cast<uint64_t>(device()) << 32) | device();
  return epoch;
}

// First-handshake failures in a row with the same uncertain TLS sign before the actor stops.
constexpr int kTlsSignsToGiveUp = 3;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

class Actor {
 public:
  Actor(const ActorOptions& options, const net::ClientSecurity& security)
      : options_(options),
        epoch_(DrawStreamEpoch()),
        jitter_(epoch_),
        tls_(security.tls),
        link_(MakeLearnerChannel(options.learner, security),
              {.stop_grace = kStopAckWait + kCloseWait + milliseconds(500),
               .authorization = security.bearer}) {
    hello_.set_actor_id(options.id);
    hello_.set_host(HostName());
    hello_.set_envs(options.envs);
    hello_.set_build_version(cli::VersionText("ubsrl"));
    hello_.set_stream_epoch(epoch_);
  }

  int Run();

 private:
  // Every helper that can end the run returns the exit code then, else nullopt.
  using MaybeExit = std::optional<int>;

  MaybeExit FirstHandshake();
  MaybeExit Setup(const v1::Experiment& experiment);
  MaybeExit Reconnect();
  // The open stream's news: acks, a snapshot, Shutdown, the end of the stream.
  MaybeExit Absorb();
  MaybeExit ApplySnapshot();
  MaybeExit OnStreamEnd();
  // Lockstep (Experiment.lockstep): the policy changes after the step just taken, so the
  // rows go to the learner and stepping waits for the snapshot of this step.
  bool AtLockstepPoint() const;
  bool CanStep() const;
  void StepOnce();
  void Push(std::unique_ptr<v1::ActorMessage> batch);
  void SendUnsent();
  void Wait(uint64_t seen_generation);
  void ScheduleRetry(const absl::Status& why);
  void AckThrough(uint64_t sequence);
  int StopOnSignal();
  int StopOnShutdown(const std::string& reason);
  // Hello.next_sequence: the oldest batch still held, else the next one to be sealed.
  uint64_t NextSequence() const {
    if (buffer_ != nullptr && !buffer_->empty()) return buffer_->oldest_sequence();
    return batcher_ != nullptr ? batcher_->last_sequence() + 1 : 1;
  }
  void LogCounters() const;

  const ActorOptions options_;
  const ActorLog log_{};
  const uint64_t epoch_;
  Rng jitter_;
  const bool tls_;
  int tls_signs_ = 0;  // first handshakes in a row that failed with a TLS hint
  Backoff backoff_;
  LearnerLink link_;
  v1::Hello hello_;
  v1::Experiment experiment_;  // of the first handshake
  LocalDims dims_;

  std::unique_ptr<EnvBatch> envs_;
  std::unique_ptr<policy::Policy> policy_;
  bool uniform_ = true;           // the newest snapshot's uniform_random: the learner's warm-up
  int64_t policy_env_steps_ = 0;  // the applied snapshot's env_steps
  uint64_t stream_seed_ = 0;      // lockstep: the run's stream seed the acting stream is from
  Rng act_rng_;
  std::unique_ptr<BatchPool> pool_;
  std::unique_ptr<Batcher> batcher_;
  std::unique_ptr<UnackedBuffer> buffer_;

  std::string snapshot_bytes_;
  proto::PolicySnapshot snapshot_;
  bool snapshot_pending_ = false;
  bool write_failed_ = false;  // the open stream refused a Write: wait for its end
  Clock::time_point next_attempt_;
  Clock::time_point opened_at_;  // of the open (or last) stream

  int64_t env_steps_ = 0, batches_sent_ = 0, batches_resent_ = 0, batches_acked_ = 0;
  uint64_t highest_sent_ = 0;
};

int Actor::Run() {
  StopSignalScope signals(LaterSignals::kRequestStopUntilExit);
  log_("learner %s, %d env(s), stream epoch %016x, %s", options_.learner, options_.envs, epoch_,
       hello_.build_version());
  if (MaybeExit e = FirstHandshake()) return *e;
  while (true) {
    if (StopRequested()) return StopOnSignal();
    uint64_t generation = 0;
    if (link_.is_open()) {
      generation = link_.inbox().generation();
      if (MaybeExit e = Absorb()) return *e;
    } else if (Clock::now() >= next_attempt_) {
      if (MaybeExit e = Reconnect()) return *e;
      continue;
    }
    if (snapshot_pending_) {
      if (MaybeExit e = ApplySnapshot()) return *e;
    }
    if (batcher_->Due(Clock::now()) && !buffer_->full()) Push(batcher_->Seal());
    // Lockstep: what the learner needs for the update after this step goes now.
    if (AtLockstepPoint() && batcher_->open_rows() > 0 && !buffer_->full()) {
      Push(batcher_->Seal());
    }
    const bool stepped = CanStep();
    if (stepped) StepOnce();
    if (link_.is_open() && !write_failed_) SendUnsent();
    if (!stepped) Wait(generation);
  }
}

// Until the first Experiment (nothing to step before it), then the set-up it allows.
Actor::MaybeExit Actor::FirstHandshake() {
  while (true) {
    if (StopRequested()) {
      log_("stopped before the learner answered");
      return cli::kExitOk;
    }
    hello_.set_next_sequence(NextSequence());
    absl::StatusOr<v1::Experiment> e = link_.Open(hello_);
    if (e.ok()) {
      opened_at_ = Clock::now();
      return Setup(*e);
    }
    if (!IsRetryable(e.status())) {
      log_("the learner refused the handshake: %s", e.status().ToString());
      return cli::kExitUsage;
    }
    // A TLS mismatch is not a learner that is not up yet: say so and stop, at once when the
    // cause is certain, else when the same sign repeats.
    const net::ConnectHint hint = net::TlsHint(std::string(e.status().message()), tls_);
    tls_signs_ = hint.text.empty() ? 0 : tls_signs_ + 1;
    if (hint.settled || tls_signs_ >= kTlsSignsToGiveUp) {
      log_("cannot connect to the learner %s: %s; %s", options_.learner, e.status().ToString(),
           hint.text);
      return cli::kExitUsage;
    }
    ScheduleRetry(e.status());
    while (Clock::now() < next_attempt_ && !StopRequested()) std::this_thread::sleep_for(kPoll);
  }
}

Actor::MaybeExit Actor::Setup(const v1::Experiment& experiment) {
  experiment_ = experiment;
  const proto::TrainConfig& config = experiment.config();
  absl::StatusOr<std::unique_ptr<EnvBatch>> envs = EnvBatch::Create(config, options_.envs);
  if (!envs.ok()) {
    log_("refusing experiment '%s': its scenario cannot be made here: %s",
         experiment.experiment_id(), envs.status().message());
    return cli::kExitUsage;
  }
  envs_ = *std::move(envs);
  dims_ = LocalDimsOf(envs_->spec());
  if (absl::Status s = CheckExperiment(experiment, hello_.build_version(), dims_); !s.ok()) {
    log_("refusing experiment '%s': %s", experiment.experiment_id(), s.message());
    return cli::kExitUsage;
  }
  int max_rows = options_.batch_transitions;
  if (experiment.max_batch_transitions() > 0 && experiment.max_batch_transitions() < max_rows) {
    max_rows = experiment.max_batch_transitions();
    log_("batches of at most %d transitions (the learner's limit)", max_rows);
  }
  const int per_step = (max_rows - 1 + options_.envs) / max_rows;  // batches one step can seal
  if (options_.max_unacked_batches < per_step) {
    log_(
        "--max-unacked-batches %d cannot hold one step of %d envs in batches of %d rows; "
        "pass at least %d",
        options_.max_unacked_batches, options_.envs, max_rows, per_step);
    return cli::kExitUsage;
  }
  const int index = experiment.actor_index();
  envs_->Start(config.seed(), index);
  act_rng_.Seed(options_.seed ? *options_.seed : ActingSeed(config.seed(), index));
  stream_seed_ = config.seed();
  pool_ = std::make_unique<BatchPool>(dims_.transition_width, max_rows,
                                      options_.max_unacked_batches + 1);
  batcher_ =
      std::make_unique<Batcher>(BatcherOptions{.experiment_id = experiment.experiment_id(),
                                               .stream_epoch = epoch_,
                                               .width = dims_.transition_width,
                                               .max_rows = max_rows,
                                               .max_age = milliseconds(options_.batch_age_ms)},
                                pool_.get());
  buffer_ = std::make_unique<UnackedBuffer>(options_.max_unacked_batches, pool_.get());
  log_("experiment '%s': %s with %d robot(s), actor index %d, waiting for the first policy",
       experiment.experiment_id(), config.scenario(), dims_.robots, index);
  return std::nullopt;
}

Actor::MaybeExit Actor::Reconnect() {
  // A learner that restarted does not know this epoch: it starts the sequence space at the
  // oldest batch still held here, so that the resent batches are accepted.
  hello_.set_next_sequence(NextSequence());
  absl::StatusOr<v1::Experiment> e = link_.Open(hello_);
  if (!e.ok()) {
    if (!IsRetryable(e.status())) {
      log_("the learner refused the handshake: %s", e.status().ToString());
      return cli::kExitUsage;
    }
    ScheduleRetry(e.status());
    return std::nullopt;
  }
  absl::Status s = CheckExperiment(*e, hello_.build_version(), dims_);
  if (s.ok()) s = CheckSameExperiment(experiment_, *e);
  if (!s.ok()) {
    log_("refusing the learner after reconnecting: %s", s.message());
    return cli::kExitUsage;
  }
  opened_at_ = Clock::now();
  write_failed_ = false;
  AckThrough(e->acked_sequence());
  buffer_->MarkAllUnsent();
  log_("reconnected: the learner holds sequence <= %d; resending %d batch(es)", e->acked_sequence(),
       buffer_->size());
  return std::nullopt;
}

Actor::MaybeExit Actor::Absorb() {
  Inbox& inbox = link_.inbox();
  // The end is read before the rest: the reader puts every message (a Shutdown too) before it
  // marks the end, so an end seen here comes with whatever preceded it, where reading the
  // end last could see a Shutdown that arrived after the check for it and take the end for a
  // lost connection (and retry, instead of stopping).
  const bool ended = inbox.ended();
  AckThrough(inbox.acked());
  std::string reason;
  if (inbox.shutdown(&reason)) return StopOnShutdown(reason);
  if (inbox.TakeSnapshot(&snapshot_bytes_)) {
    if (!snapshot_.ParseFromString(snapshot_bytes_)) {
      log_("the learner sent a policy snapshot that does not parse (%d bytes)",
           snapshot_bytes_.size());
      return cli::kExitFailure;
    }
    snapshot_pending_ = true;
  }
  if (ended) return OnStreamEnd();
  return std::nullopt;
}

Actor::MaybeExit Actor::OnStreamEnd() {
  const absl::Status status = link_.Close();
  if (Clock::now() - opened_at_ >= kGoodStream) backoff_.Reset();
  if (!IsRetryable(status)) {
    log_("the learner ended the stream: %s", status.ToString());
    return cli::kExitFailure;
  }
  ScheduleRetry(status.ok() ? absl::UnavailableError("the learner closed the stream") : status);
  return std::nullopt;
}

Actor::MaybeExit Actor::ApplySnapshot() {
  if (policy_ != nullptr && batcher_->open_rows() > 0 &&
      batcher_->open_version() != snapshot_.version()) {
    if (buffer_->full()) return std::nullopt;  // sealing must wait for room; keep stepping
    Push(batcher_->Seal());
  }
  snapshot_pending_ = false;
  if (absl::Status s = CheckSnapshot(snapshot_, dims_); !s.ok()) {
    log_("refusing the learner's policy: %s", s.message());
    return cli::kExitUsage;
  }
  snapshot_.set_exploration_noise(snapshot_.exploration_noise() * options_.noise_scale);
  const bool first = policy_ == nullptr;
  if (first) {
    absl::StatusOr<std::unique_ptr<policy::Policy>> made =
        policy::Policy::Create(snapshot_, options_.envs);
    if (!made.ok()) {
      log_("the learner's policy snapshot is invalid: %s", made.status().message());
      return cli::kExitFailure;
    }
    policy_ = *std::move(made);
    log_("policy version %d (%s, exploration noise %g)%s", policy_->version(),
         policy::ActionRuleName(policy_->action_rule()), policy_->exploration_noise(),
         snapshot_.uniform_random() ? ": uniform random actions during the learner's warm-up" : "");
  } else if (absl::Status s = policy_->Load(snapshot_); !s.ok()) {
    log_("the learner's policy snapshot version %d is invalid: %s", snapshot_.version(),
         s.message());
    return cli::kExitFailure;
  }
  if (uniform_ && !snapshot_.uniform_random() && !first) {
    log_("policy version %d: the warm-up is over, acting with the policy", policy_->version());
  }
  uniform_ = snapshot_.uniform_random();
  policy_env_steps_ = snapshot_.env_steps();
  // Lockstep: the acting stream follows the run's stream seed, re-drawn at each checkpoint,
  // as the local trainer's does (LearningLoopOptions.on_reseed).
  if (experiment_.lockstep() && snapshot_.stream_seed() != stream_seed_) {
    stream_seed_ = snapshot_.stream_seed();
    act_rng_.Seed(ActingSeed(stream_seed_, experiment_.actor_index()));
  }
  return std::nullopt;
}

bool Actor::AtLockstepPoint() const {
  return experiment_.lockstep() && algo::ActingChangesAfter(experiment_.config(), env_steps_);
}

bool Actor::CanStep() const {
  if (policy_ == nullptr) return false;
  // Lockstep: after a step at which the policy changes, only with that step's policy.
  if (AtLockstepPoint() && policy_env_steps_ < env_steps_) return false;
  if (link_.is_open()) return buffer_->free() >= batcher_->SealsAfter(envs_->size());
  return !buffer_->full();
}

void Actor::StepOnce() {
  envs_->Step(*policy_, /*random=*/uniform_, act_rng_);
  env_steps_ += envs_->size();
  const Clock::time_point now = Clock::now();
  for (int e = 0; e < envs_->size(); ++e) {
    if (std::unique_ptr<v1::ActorMessage> sealed =
            batcher_->Add(envs_->row(e), envs_->episode_end(e), policy_->version(), now)) {
      Push(std::move(sealed));
    }
  }
}

void Actor::Push(std::unique_ptr<v1::ActorMessage> batch) {
  const int64_t dropped = buffer_->Push(std::move(batch));
  if (dropped > 0) {
    log_(
        "disconnected with %d unacked batches: dropped the oldest (%d transitions; %d dropped "
        "in all)",
        buffer_->capacity(), dropped, buffer_->dropped_transitions());
  }
}

void Actor::SendUnsent() {
  while (const v1::ActorMessage* m = buffer_->NextUnsent()) {
    if (!link_.Write(*m)) {
      write_failed_ = true;  // the reader sees the end next
      return;
    }
    buffer_->MarkSent();
    ++batches_sent_;
    const uint64_t sequence = m->batch().sequence();
    if (sequence <= highest_sent_) ++batches_resent_;
    highest_sent_ = std::max(highest_sent_, sequence);
  }
}

void Actor::Wait(uint64_t seen_generation) {
  if (link_.is_open()) {
    link_.inbox().Wait(seen_generation, absl::FromChrono(kPoll));
    return;
  }
  const Clock::duration left = next_attempt_ - Clock::now();
  if (left > Clock::duration::zero())
    std::this_thread::sleep_for(std::min<Clock::duration>(left, kPoll));
}

void Actor::ScheduleRetry(const absl::Status& why) {
  const milliseconds delay = backoff_.Next(jitter_);
  next_attempt_ = Clock::now() + delay;
  log_("learner %s: %s; retry %d in %.2f s%s", options_.learner, why.ToString(), backoff_.attempt(),
       Seconds(delay),
       buffer_ != nullptr ? absl::StrFormat(" (%d batch(es) unacked)", buffer_->size()) : "");
}

void Actor::AckThrough(uint64_t sequence) {
  if (buffer_ != nullptr) batches_acked_ += buffer_->AckThrough(sequence);
}

int Actor::StopOnSignal() {
  if (!link_.is_open()) {
    log_("stopping (signal) while disconnected: %d unacked batch(es) and %d open rows are lost",
         buffer_->size(), batcher_->open_rows());
    LogCounters();
    return cli::kExitOk;
  }
  log_("stopping (signal): sending what is batched, waiting up to %.1f s for acks",
       Seconds(kStopAckWait));
  const Clock::time_point deadline = Clock::now() + kStopAckWait;
  Inbox& inbox = link_.inbox();
  while (Clock::now() < deadline && !inbox.ended()) {
    const uint64_t generation = inbox.generation();
    AckThrough(inbox.acked());
    if (batcher_->open_rows() > 0 && !buffer_->full()) Push(batcher_->Seal());
    if (!write_failed_) SendUnsent();
    if (buffer_->empty() && batcher_->open_rows() == 0) break;
    inbox.Wait(generation, absl::FromChrono(kPoll));
  }
  AckThrough(inbox.acked());
  if (!inbox.ended()) {
    link_.WritesDone();
    inbox.WaitEnded(absl::FromChrono(kCloseWait));
  }
  link_.Close().IgnoreError();  // the end of a stream this actor ends
  if (!buffer_->empty() || batcher_->open_rows() > 0) {
    log_("%d batch(es) not acked and %d rows not sent at exit", buffer_->size(),
         batcher_->open_rows());
  }
  LogCounters();
  return cli::kExitOk;
}

int Actor::StopOnShutdown(const std::string& reason) {
  log_("the learner is shutting down (%s): closing the stream", reason);
  Inbox& inbox = link_.inbox();
  if (!inbox.ended()) {
    link_.WritesDone();
    inbox.WaitEnded(absl::FromChrono(kStopAckWait));
  }
  AckThrough(inbox.acked());
  link_.Close().IgnoreError();
  LogCounters();
  return cli::kExitOk;
}

void Actor::LogCounters() const {
  log_(
      "env steps %d, batches sent %d (resent %d), acked %d, dropped %d (%d transitions), "
      "last policy version %d",
      env_steps_, batches_sent_, batches_resent_, batches_acked_,
      buffer_ != nullptr ? buffer_->dropped_batches() : 0,
      buffer_ != nullptr ? buffer_->dropped_transitions() : 0,
      policy_ != nullptr ? policy_->version() : 0);
}

}  // namespace

std::string DefaultActorId() {
  std::string id = absl::StrFormat("%s-%d", HostName(), getpid());
  for (char& c : id) {
    if (!IdChar(c)) c = '-';
  }
  if (id.size() > 64) id.erase(0, id.size() - 64);  // keep the pid
  return id;
}

bool ValidActorId(const std::string& id) {
  return !id.empty() && id.size() <= 64 && std::ranges::all_of(id, IdChar);
}

int RunActor(const ActorOptions& options) {
  ActorOptions o = options;
  if (o.id.empty()) o.id = DefaultActorId();
  log::Init("ubsrl-actor[" + o.id + "]");
  absl::StatusOr<net::ClientSecurity> security = net::MakeClientSecurity(o.security);
  if (!security.ok()) {
    cli::PrintError("ubsrl-actor", std::string(security.status().message()));
    return cli::kExitUsage;
  }
  if (!security->warning.empty()) cli::PrintError("ubsrl-actor", "warning: " + security->warning);
  return Actor(o, *security).Run();
}

}  // namespace ubsrl::actor

#include "server/learner/learner_service.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/escaping.h"
#include "absl/strings/str_format.h"
#include "common/cli/cli_app.h"
#include "common/net/security.h"

namespace ubsrl::learner {
namespace {

// The build version actors must match (their Hello.build_version).
const std::string& BuildVersion() {
  static const std::string* version = new std::string(cli::VersionText("ubsrl"));
  return *version;
}

grpc::Status ToGrpc(const absl::Status& s) {
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), std::string(s.message()));
}

}  // namespace

// One actor's stream. Lifetime: gRPC holds one reference until OnDone(); the service takes
// a reference while it calls into the reactor from another thread (PublishSnapshot,
// ResumeParked, BeginShutdown), so the reactor is deleted by whichever drops the last one.
// Every gRPC operation is started outside mu_ (gRPC may run a reaction inline).
// At most one read and one write are outstanding at any time; reads are started only by
// OnReadDone or by Resume of a parked stream (when no read is outstanding).
class LearnerService::ConnectReactor final
    : public grpc::ServerBidiReactor<v1::ActorMessage, v1::LearnerMessage> {
 public:
  ConnectReactor(LearnerService* service, grpc::CallbackServerContext* context)
      : service_(service), context_(context), peer_(context->peer()) {
    service_->Register(this);
    StartRead(&in_);
  }

  void Ref() { refs_.fetch_add(1, std::memory_order_relaxed); }
  void Unref() {
    if (refs_.fetch_sub(1, std::memory_order_acq_rel) == 1) delete this;
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the actor closed its side, or the call died
      RequestFinish(grpc::Status::OK);
      return;
    }
    if (record_ == nullptr) {
      OnHello();
      return;
    }
    if (in_.kind_case() != v1::ActorMessage::kBatch) {
      Refuse("message",
             absl::InvalidArgumentError(
                 "message: after the hello an actor sends only transition batches"),
             0);
      return;
    }
    OnBatch();
  }

  void OnWriteDone(bool ok) override {
    bool start = false, finish = false;
    {
      MutexLock lock(&mu_);
      writing_ = false;
      if (!ok) finish_requested_ = true;  // the stream is gone
      start = NextWriteLocked();
      finish = !start && TakeFinishLocked();
    }
    if (start) StartWrite(&out_);
    if (finish) Finish(finish_status_);
  }

  void OnCancel() override {
    RequestFinish(grpc::Status(grpc::StatusCode::CANCELLED, "the stream was cancelled"));
  }

  void OnDone() override {
    service_->Unregister(this);
    if (record_ != nullptr) service_->actors_.Detach(*record_, serial_);
    Unref();
  }

  // A newer snapshot, a pending ack or shutdown may be waiting: start the next write.
  void Nudge() {
    bool start = false, finish = false;
    {
      MutexLock lock(&mu_);
      start = NextWriteLocked();
      finish = !start && TakeFinishLocked();
    }
    if (start) StartWrite(&out_);
    if (finish) Finish(finish_status_);
  }

  // The queue had no room for pending_: try again; on success ack it and read on.
  // Returns whether the stream is still parked.
  bool Resume() {
    {
      MutexLock lock(&mu_);
      if (pending_ == nullptr) return false;
      if (finish_requested_) {
        // The stream went away while its batch waited: not acked (a reconnecting actor
        // resends it), not stored; counted, so that received = stored + the rest.
        service_->counters_->Discarded(pending_->batch.count());
        pending_.reset();
        return false;
      }
    }
    if (!Enqueue()) return true;
    StartRead(&in_);
    return false;
  }

  void Shutdown(const std::string& reason) {
    {
      MutexLock lock(&mu_);
      shutdown_reason_ = reason;
      shutdown_pending_ = true;
      finish_status_ =
          grpc::Status(grpc::StatusCode::UNAVAILABLE, "the learner is shutting down: " + reason);
    }
    Nudge();
  }

 private:
  ~ConnectReactor() override = default;

  void OnHello() {
    if (in_.kind_case() != v1::ActorMessage::kHello) {
      Refuse("handshake",
             absl::InvalidArgumentError("handshake: the first message of a stream must be a hello"),
             0);
      return;
    }
    const v1::Hello& hello = in_.hello();
    if (absl::Status s = ValidateHello(hello); !s.ok()) {
      Refuse("handshake", s, 0);
      return;
    }
    if (hello.build_version() != BuildVersion()) {
      Refuse("handshake",
             absl::FailedPreconditionError(absl::StrFormat(
                 "handshake: actor build '%s' differs from the learner's '%s'; run the same "
                 "build on both",
                 absl::CHexEscape(hello.build_version()), BuildVersion())),
             0);
      return;
    }
    // Lockstep: one actor of one env, whose steps are the run's (Experiment.lockstep).
    const bool lockstep = service_->core_->experiment().lockstep();
    if (lockstep && hello.envs() != 1) {
      Refuse("handshake",
             absl::FailedPreconditionError(absl::StrFormat(
                 "handshake: this learner runs in lockstep with one actor of one env; the "
                 "actor has %d envs (--envs 1)",
                 hello.envs())),
             0);
      return;
    }
    const ActorRegistry::Attached a = service_->actors_.Attach(hello, lockstep ? 1 : 0);
    if (a.record == nullptr) {
      Refuse("handshake",
             absl::FailedPreconditionError(absl::StrFormat(
                 "handshake: this learner runs in lockstep with one actor, which is not '%s'",
                 hello.actor_id())),
             0);
      return;
    }
    record_ = a.record;
    serial_ = a.stream_serial;
    epoch_ = hello.stream_epoch();
    {
      MutexLock lock(&mu_);
      experiment_pending_ = true;
      acked_on_hello_ = a.acked_sequence;
    }
    Nudge();
    StartRead(&in_);
  }

  void OnBatch() {
    v1::TransitionBatch& b = *in_.mutable_batch();
    const int64_t count = std::max(b.count(), 0);
    service_->counters_->Received(1, count);
    if (ActorRegistry::Superseded(*record_, serial_)) {
      Refuse("sequence",
             absl::FailedPreconditionError(
                 "sequence: a newer stream of this actor has connected; this one is closed"),
             count);
      return;
    }
    const LearnerCore& core = *service_->core_;
    if (absl::Status s = ValidateBatch(b, core.experiment().experiment_id(), epoch_, core.layout(),
                                       service_->limits_);
        !s.ok()) {
      Refuse(RefusalReason(s), s, count);
      return;
    }
    std::string why;
    const uint64_t last = record_->last_sequence.load(std::memory_order_relaxed);
    switch (CheckSequence(b.sequence(), previous_sequence_, last, &why)) {
      case SequenceVerdict::kRefuse:
        Refuse("sequence", absl::FailedPreconditionError("sequence: " + why), count);
        return;
      case SequenceVerdict::kDuplicate:
        previous_sequence_ = b.sequence();
        service_->counters_->Duplicate(count);
        record_->resent.fetch_add(count, std::memory_order_relaxed);
        Ack(b.sequence());
        StartRead(&in_);
        return;
      case SequenceVerdict::kAccept:
        break;
    }
    previous_sequence_ = b.sequence();
    {
      MutexLock lock(&mu_);
      pending_ = std::make_unique<IngestItem>();
      pending_->batch.Swap(&b);
      pending_->actor = record_;
    }
    while (!Enqueue()) {
      if (service_->Park(this)) return;  // ResumeParked() retries
    }
    StartRead(&in_);
  }

  // Moves pending_ into the core's queue; on success the batch is the actor's newest accepted
  // one and is acked.
  bool Enqueue() {
    uint64_t sequence = 0, version = 0;
    int64_t count = 0;
    {
      MutexLock lock(&mu_);
      sequence = pending_->batch.sequence();
      version = pending_->batch.policy_version();
      count = pending_->batch.count();
      if (!service_->core_->TryEnqueue(pending_)) return false;
      pending_.reset();
    }
    record_->last_sequence.store(sequence, std::memory_order_relaxed);
    record_->env_steps.fetch_add(count, std::memory_order_relaxed);
    uint64_t seen = record_->policy_version.load(std::memory_order_relaxed);
    while (version > seen && !record_->policy_version.compare_exchange_weak(
                                 seen, version, std::memory_order_relaxed)) {
    }
    Ack(sequence);
    return true;
  }

  void Ack(uint64_t sequence) {
    {
      MutexLock lock(&mu_);
      ack_pending_ = std::max(ack_pending_, sequence);
    }
    Nudge();
  }

  // Ends the stream with `status`; its `count` transitions are counted as refused.
  void Refuse(const std::string& reason, const absl::Status& status, int64_t count) {
    service_->counters_->Refused(reason, count);
    RequestFinish(ToGrpc(status));
  }

  void RequestFinish(grpc::Status status) {
    bool finish = false;
    {
      MutexLock lock(&mu_);
      if (finish_requested_) return;
      finish_requested_ = true;
      finish_status_ = std::move(status);
      finish = TakeFinishLocked();
    }
    if (finish) Finish(finish_status_);
  }

  // Picks the next message into out_ (experiment, newest snapshot, ack, shutdown); true when
  // the caller must StartWrite(&out_) after releasing mu_.
  bool NextWriteLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (writing_ || finish_called_) return false;
    if (finish_requested_ && !shutdown_pending_) return false;
    if (experiment_pending_) {
      out_.Clear();
      v1::Experiment* e = out_.mutable_experiment();
      *e = service_->core_->experiment();
      e->set_build_version(BuildVersion());
      e->set_acked_sequence(acked_on_hello_);
      e->set_actor_index(record_->index);
      e->set_max_batch_transitions(service_->limits_.max_transitions);
      experiment_pending_ = false;
      writing_ = true;
      return true;
    }
    if (record_ == nullptr) return false;  // no hello yet: its status alone ends it
    if (!snapshot_sent_ || service_->snapshot_.version() > sent_version_ + 1) {
      std::shared_ptr<const PublishedSnapshot> snapshot = service_->snapshot_.Load();
      if (snapshot != nullptr && (!snapshot_sent_ || snapshot->version > sent_version_)) {
        out_.Clear();
        out_.set_policy_snapshot(snapshot->bytes);
        sent_version_ = snapshot->version;
        snapshot_sent_ = true;
        writing_ = true;
        return true;
      }
    }
    if (ack_pending_ > ack_sent_) {
      out_.Clear();
      out_.mutable_ack()->set_stream_epoch(epoch_);
      out_.mutable_ack()->set_sequence(ack_pending_);
      ack_sent_ = ack_pending_;
      writing_ = true;
      return true;
    }
    if (shutdown_pending_ && !shutdown_sent_) {
      out_.Clear();
      out_.mutable_shutdown()->set_reason(shutdown_reason_);
      shutdown_sent_ = true;
      finish_requested_ = true;
      writing_ = true;
      return true;
    }
    return false;
  }

  // Whether the caller must call Finish(finish_status_) now (once, with no write in flight).
  bool TakeFinishLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (!finish_requested_ || finish_called_ || writing_) return false;
    if (shutdown_pending_ && !shutdown_sent_ && record_ != nullptr) return false;
    finish_called_ = true;
    return true;
  }

  LearnerService* service_;
  grpc::CallbackServerContext* context_;
  const std::string peer_;
  std::atomic<int> refs_{1};  // gRPC's, until OnDone

  // Reaction-thread state: a read completes before the next starts, so these need no lock.
  v1::ActorMessage in_;
  std::shared_ptr<ActorRecord> record_;
  uint64_t serial_ = 0, epoch_ = 0, previous_sequence_ = 0;

  Mutex mu_;
  std::unique_ptr<IngestItem> pending_ ABSL_GUARDED_BY(mu_);  // accepted, not yet queued
  v1::LearnerMessage out_;  // written under mu_ while !writing_; read by gRPC while writing_
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool experiment_pending_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t acked_on_hello_ ABSL_GUARDED_BY(mu_) = 0;
  bool snapshot_sent_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t sent_version_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t ack_pending_ ABSL_GUARDED_BY(mu_) = 0, ack_sent_ ABSL_GUARDED_BY(mu_) = 0;
  bool shutdown_pending_ ABSL_GUARDED_BY(mu_) = false, shutdown_sent_ ABSL_GUARDED_BY(mu_) = false;
  std::string shutdown_reason_ ABSL_GUARDED_BY(mu_);
  bool finish_requested_ ABSL_GUARDED_BY(mu_) = false, finish_called_ ABSL_GUARDED_BY(mu_) = false;
  grpc::Status finish_status_;  // set under mu_ before finish_called_, read after
};

// WatchStatus: the ticker thread writes one status per interval.
class LearnerService::StatusWatcher final : public grpc::ServerWriteReactor<v1::LearnerStatus> {
 public:
  StatusWatcher(LearnerService* service, double interval) : service_(service), interval_(interval) {
    service_->RegisterWatcher(this);
  }

  // As ConnectReactor's: gRPC's reference until OnDone, the ticker's while it ticks.
  void Ref() { refs_.fetch_add(1, std::memory_order_relaxed); }
  void Unref() {
    if (refs_.fetch_sub(1, std::memory_order_acq_rel) == 1) delete this;
  }

  // From the ticker: write if due and idle.
  void Tick(std::chrono::steady_clock::time_point now) {
    {
      MutexLock lock(&mu_);
      if (writing_ || done_ || now < next_) return;
      next_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double>(interval_));
      out_.Clear();
      service_->core_->FillStatus(&out_);
      writing_ = true;
    }
    StartWrite(&out_);
  }

  void OnWriteDone(bool ok) override {
    bool finish = false;
    {
      MutexLock lock(&mu_);
      writing_ = false;
      if (!ok) done_ = true;
      if (done_ && !finished_) finish = finished_ = true;
    }
    if (finish) Finish(grpc::Status::OK);
  }

  void OnCancel() override {
    bool finish = false;
    {
      MutexLock lock(&mu_);
      done_ = true;
      // With a write in flight, OnWriteDone finishes.
      if (!writing_ && !finished_) finish = finished_ = true;
    }
    if (finish) Finish(grpc::Status::CANCELLED);
  }

  void OnDone() override {
    service_->UnregisterWatcher(this);
    Unref();
  }

 private:
  ~StatusWatcher() override = default;

  LearnerService* service_;
  double interval_;
  std::atomic<int> refs_{1};
  Mutex mu_;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool done_ ABSL_GUARDED_BY(mu_) = false;
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
  std::chrono::steady_clock::time_point next_ ABSL_GUARDED_BY(mu_){};
  v1::LearnerStatus out_;
};

LearnerService::LearnerService(LearnerCore* core, IngestCounters* counters, BatchLimits limits)
    : core_(core), counters_(counters), limits_(limits) {
  ticker_ = std::thread([this] {
    while (!stop_ticker_.load(std::memory_order_acquire)) {
      TickWatchers();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
}

LearnerService::~LearnerService() {
  stop_ticker_.store(true, std::memory_order_release);
  ticker_.join();
}

namespace {

// A Connect call refused before it began: ends at once with `status`.
class RefusedStream final : public grpc::ServerBidiReactor<v1::ActorMessage, v1::LearnerMessage> {
 public:
  explicit RefusedStream(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

// A WatchStatus call refused before it began.
class RefusedWatch final : public grpc::ServerWriteReactor<v1::LearnerStatus> {
 public:
  explicit RefusedWatch(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

grpc::Status LearnerService::Authenticate(const grpc::CallbackServerContext& context) {
  grpc::Status s = net::CheckBearer(context, token_);
  if (!s.ok()) unauthenticated_.fetch_add(1, std::memory_order_relaxed);
  return s;
}

grpc::ServerBidiReactor<v1::ActorMessage, v1::LearnerMessage>* LearnerService::Connect(
    grpc::CallbackServerContext* context) {
  if (grpc::Status s = Authenticate(*context); !s.ok()) return new RefusedStream(s);
  {
    MutexLock lock(&streams_mu_);
    if (shutting_down_) {
      return new RefusedStream(
          grpc::Status(grpc::StatusCode::UNAVAILABLE, "the learner is shutting down"));
    }
  }
  return new ConnectReactor(this, context);
}

grpc::ServerUnaryReactor* LearnerService::GetStatus(grpc::CallbackServerContext* context,
                                                    const v1::GetStatusRequest* /*request*/,
                                                    v1::LearnerStatus* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  grpc::Status s = Authenticate(*context);
  if (s.ok()) core_->FillStatus(response);
  reactor->Finish(s);
  return reactor;
}

grpc::ServerWriteReactor<v1::LearnerStatus>* LearnerService::WatchStatus(
    grpc::CallbackServerContext* context, const v1::WatchStatusRequest* request) {
  if (grpc::Status s = Authenticate(*context); !s.ok()) return new RefusedWatch(s);
  double interval = request->interval_seconds();
  if (!(interval > 0)) interval = 1.0;
  return new StatusWatcher(this, std::max(interval, 0.05));
}

void LearnerService::PublishSnapshot(std::shared_ptr<const PublishedSnapshot> snapshot) {
  const uint64_t version = snapshot->version;
  snapshot_.Publish(std::move(snapshot), version + 1);
  std::vector<ConnectReactor*> streams;
  {
    MutexLock lock(&streams_mu_);
    streams = streams_;
    for (ConnectReactor* r : streams) r->Ref();
  }
  for (ConnectReactor* r : streams) {
    r->Nudge();
    r->Unref();
  }
}

uint64_t LearnerService::snapshot_version() const {
  const uint64_t cell = snapshot_.version();
  return cell > 0 ? cell - 1 : 0;
}

bool LearnerService::Park(ConnectReactor* reactor) {
  MutexLock lock(&streams_mu_);
  if (shutting_down_) return false;
  reactor->Ref();
  parked_.push_back(reactor);
  any_parked_.store(true, std::memory_order_release);
  return true;
}

void LearnerService::ResumeParked() {
  if (!any_parked_.load(std::memory_order_acquire)) return;
  std::vector<ConnectReactor*> parked;
  {
    MutexLock lock(&streams_mu_);
    parked.swap(parked_);
    any_parked_.store(false, std::memory_order_release);
  }
  std::vector<ConnectReactor*> still;
  for (ConnectReactor* r : parked) {
    if (r->Resume()) {
      still.push_back(r);
    } else {
      r->Unref();
    }
  }
  if (still.empty()) return;
  MutexLock lock(&streams_mu_);
  parked_.insert(parked_.end(), still.begin(), still.end());
  any_parked_.store(true, std::memory_order_release);
}

void LearnerService::BeginShutdown(const std::string& reason) {
  std::vector<ConnectReactor*> streams;
  {
    MutexLock lock(&streams_mu_);
    shutting_down_ = true;
    shutdown_reason_ = reason;
    streams = streams_;
    for (ConnectReactor* r : streams) r->Ref();
  }
  ResumeParked();  // the core takes every pending batch now (see the header)
  for (ConnectReactor* r : streams) {
    r->Shutdown(reason);
    r->Unref();
  }
}

int LearnerService::open_streams() const {
  MutexLock lock(&streams_mu_);
  return static_cast<int>(streams_.size());
}

void LearnerService::Register(ConnectReactor* reactor) {
  MutexLock lock(&streams_mu_);
  streams_.push_back(reactor);
}

void LearnerService::Unregister(ConnectReactor* reactor) {
  MutexLock lock(&streams_mu_);
  streams_.erase(std::remove(streams_.begin(), streams_.end(), reactor), streams_.end());
}

void LearnerService::RegisterWatcher(StatusWatcher* watcher) {
  MutexLock lock(&watchers_mu_);
  watchers_.push_back(watcher);
}

void LearnerService::UnregisterWatcher(StatusWatcher* watcher) {
  MutexLock lock(&watchers_mu_);
  watchers_.erase(std::remove(watchers_.begin(), watchers_.end(), watcher), watchers_.end());
}

void LearnerService::TickWatchers() {
  const auto now = std::chrono::steady_clock::now();
  std::vector<StatusWatcher*> watchers;
  {
    MutexLock lock(&watchers_mu_);
    watchers = watchers_;
    for (StatusWatcher* w : watchers) w->Ref();
  }
  for (StatusWatcher* w : watchers) {
    w->Tick(now);
    w->Unref();
  }
}

}  // namespace ubsrl::learner

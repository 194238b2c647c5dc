#include "server/learner/bench/raw_ingest_service.h"

#include <algorithm>

#include "absl/base/thread_annotations.h"
#include "common/concurrency/mutex.h"

namespace ubsrl::learner::bench {

// One stream. gRPC deletes nothing: OnDone deletes the reactor. Every gRPC operation is
// started outside mu_; at most one read and one write are outstanding.
class RawIngestService::Reactor final
    : public grpc::ServerBidiReactor<v1::ActorMessage, v1::LearnerMessage> {
 public:
  explicit Reactor(RawIngestService* service) : service_(service) { StartRead(&in_); }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the actor half-closed, or the call died
      RequestFinish();
      return;
    }
    {
      MutexLock lock(&mu_);
      if (in_.has_hello()) {
        epoch_ = in_.hello().stream_epoch();
        experiment_pending_ = true;
        service_->streams_.fetch_add(1, std::memory_order_relaxed);
      } else {
        service_->batches_.fetch_add(1, std::memory_order_relaxed);
        service_->transitions_.fetch_add(in_.batch().count(), std::memory_order_relaxed);
        ack_pending_ = std::max(ack_pending_, in_.batch().sequence());
      }
    }
    Nudge();
    StartRead(&in_);
  }

  void OnWriteDone(bool ok) override {
    {
      MutexLock lock(&mu_);
      writing_ = false;
      if (!ok) finish_requested_ = true;
    }
    Nudge();
  }

  void OnCancel() override { RequestFinish(); }
  void OnDone() override { delete this; }

 private:
  void RequestFinish() {
    {
      MutexLock lock(&mu_);
      finish_requested_ = true;
    }
    Nudge();
  }

  // Starts the next write (experiment, else the newest ack), else the Finish once asked.
  void Nudge() {
    bool write = false, finish = false;
    {
      MutexLock lock(&mu_);
      if (writing_ || finished_) return;
      if (finish_requested_) {
        finish = finished_ = true;
      } else if (experiment_pending_) {
        out_.Clear();
        *out_.mutable_experiment() = service_->experiment_;
        experiment_pending_ = false;
        write = writing_ = true;
      } else if (ack_pending_ > ack_sent_) {
        out_.Clear();
        out_.mutable_ack()->set_stream_epoch(epoch_);
        out_.mutable_ack()->set_sequence(ack_pending_);
        ack_sent_ = ack_pending_;
        write = writing_ = true;
      }
    }
    if (write) StartWrite(&out_);
    if (finish) Finish(grpc::Status::OK);
  }

  RawIngestService* service_;
  v1::ActorMessage in_;  // the reaction thread's: a read completes before the next starts
  Mutex mu_;
  v1::LearnerMessage out_;  // written under mu_ while !writing_; read by gRPC while writing_
  uint64_t epoch_ ABSL_GUARDED_BY(mu_) = 0;
  bool experiment_pending_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t ack_pending_ ABSL_GUARDED_BY(mu_) = 0, ack_sent_ ABSL_GUARDED_BY(mu_) = 0;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool finish_requested_ ABSL_GUARDED_BY(mu_) = false, finished_ ABSL_GUARDED_BY(mu_) = false;
};

grpc::ServerBidiReactor<v1::ActorMessage, v1::LearnerMessage>* RawIngestService::Connect(
    grpc::CallbackServerContext* /*context*/) {
  return new Reactor(this);
}

}  // namespace ubsrl::learner::bench

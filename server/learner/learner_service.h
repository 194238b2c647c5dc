// The gRPC side of the learner (docs/design.md §3): the ubsrl.v1.Learner service on the callback
// API.
//   Connect      one bidirectional reactor per actor: validates every message
//                (batch_validation.h, the sequence rule of actor_registry.h), hands accepted
//                batches to the core's bounded queue and acks them; when the queue is full it
//                stops reading that stream (gRPC flow control then slows the actor: nothing is
//                dropped, no thread blocks, memory stays bounded) until the core Resume()s it.
//                Down the stream: the Experiment, the newest parameter snapshot whenever one is
//                published (a lagging actor gets the newest, never a queue of old ones), acks,
//                and Shutdown when the learner stops.
//   GetStatus    the core's status now; WatchStatus: one per interval, until cancelled.
// With a token required (RequireToken), every call of the three without the right
// "authorization: Bearer <token>" metadata ends at once with UNAUTHENTICATED (counted).
// Refusals end the stream with a status whose message names the problem; their transitions
// are counted by reason and nothing of them is stored.
// Thread-safety: every public method may be called from any thread.
#ifndef UBSRL_SERVER_LEARNER_LEARNER_SERVICE_H_
#define UBSRL_SERVER_LEARNER_LEARNER_SERVICE_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "common/algo/transition.h"
#include "common/concurrency/mutex.h"
#include "common/concurrency/snapshot_cell.h"
#include "server/learner/actor_registry.h"
#include "server/learner/batch_validation.h"
#include "server/learner/ingest_counters.h"
#include "ubsrl/v1/learner_service.grpc.pb.h"

namespace ubsrl::learner {

// A parameter snapshot as the service holds it: serialized once, sent as is.
struct PublishedSnapshot {
  uint64_t version = 0;  // PolicySnapshot.version
  std::string bytes;     // a serialized proto::PolicySnapshot
};

// An accepted batch on its way to the learner thread.
struct IngestItem {
  v1::TransitionBatch batch;
  std::shared_ptr<ActorRecord> actor;
};

// What the service needs of the learner it fronts.
class LearnerCore {
 public:
  virtual ~LearnerCore() = default;
  // Fixed before the service starts.
  virtual const v1::Experiment& experiment() const = 0;
  virtual const algo::TransitionLayout& layout() const = 0;
  // Takes `item` (moving from it) when the queue has room; false leaves it untouched. Once
  // the learner has stopped taking items it takes every item, counted as discarded. Never
  // blocks. Called from reactor threads.
  virtual bool TryEnqueue(std::unique_ptr<IngestItem>& item) = 0;
  // The learner's status now, without waiting for the learner thread.
  virtual void FillStatus(v1::LearnerStatus* status) = 0;
};

class LearnerService final : public v1::Learner::CallbackService {
 public:
  LearnerService(LearnerCore* core, IngestCounters* counters, BatchLimits limits);
  ~LearnerService() override;

  grpc::ServerBidiReactor<v1::ActorMessage, v1::LearnerMessage>* Connect(
      grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* GetStatus(grpc::CallbackServerContext* context,
                                      const v1::GetStatusRequest* request,
                                      v1::LearnerStatus* response) override;
  grpc::ServerWriteReactor<v1::LearnerStatus>* WatchStatus(
      grpc::CallbackServerContext* context, const v1::WatchStatusRequest* request) override;

  // Publishes a new parameter snapshot (versions strictly rising, the first may be 0) and
  // pushes it down every open stream. Called by the learner thread.
  void PublishSnapshot(std::shared_ptr<const PublishedSnapshot> snapshot);
  uint64_t snapshot_version() const;

  // Retries the streams parked on a full queue. Called by the learner thread after it took
  // items from the queue; cheap when none is parked.
  void ResumeParked();

  // Sends Shutdown down every stream and ends them; new streams are refused (UNAVAILABLE).
  // Status calls keep working. Called once, by the thread stopping the learner, after the
  // core stopped refusing items (its TryEnqueue takes, and counts, everything from then on):
  // the streams parked on the full queue are resumed, and none parks again.
  void BeginShutdown(const std::string& reason);

  // Every call from now on must carry `token` (common/net/token.h); empty: none required.
  // Called before the server starts.
  void RequireToken(std::string token) { token_ = std::move(token); }
  // Calls refused for a missing or wrong token.
  int64_t unauthenticated_calls() const { return unauthenticated_.load(std::memory_order_relaxed); }

  ActorRegistry& actors() { return actors_; }
  int open_streams() const;

  class ConnectReactor;
  class StatusWatcher;

 private:
  friend class ConnectReactor;
  friend class StatusWatcher;

  // Holds `reactor` (its pending batch did not fit) for ResumeParked(); false, holding
  // nothing, once BeginShutdown() has begun: the reactor enqueues again, and succeeds.
  bool Park(ConnectReactor* reactor);
  void Register(ConnectReactor* reactor);
  void Unregister(ConnectReactor* reactor);
  void RegisterWatcher(StatusWatcher* watcher);
  void UnregisterWatcher(StatusWatcher* watcher);
  void TickWatchers();
  // OK, or the UNAUTHENTICATED status to end the call with (counted).
  grpc::Status Authenticate(const grpc::CallbackServerContext& context);

  LearnerCore* core_;
  IngestCounters* counters_;
  const BatchLimits limits_;
  ActorRegistry actors_;
  std::string token_;
  std::atomic<int64_t> unauthenticated_{0};

  // The newest serialized snapshot: published by the learner thread, read by every reactor
  // (lock-free, common/concurrency/snapshot_cell.h).
  concurrency::SnapshotCell<PublishedSnapshot> snapshot_;  // cell version = snapshot version + 1

  mutable Mutex streams_mu_;
  std::vector<ConnectReactor*> streams_ ABSL_GUARDED_BY(streams_mu_);
  std::vector<ConnectReactor*> parked_ ABSL_GUARDED_BY(streams_mu_);
  std::atomic<bool> any_parked_{false};
  bool shutting_down_ ABSL_GUARDED_BY(streams_mu_) = false;
  std::string shutdown_reason_ ABSL_GUARDED_BY(streams_mu_);

  Mutex watchers_mu_;
  std::vector<StatusWatcher*> watchers_ ABSL_GUARDED_BY(watchers_mu_);
  std::atomic<bool> stop_ticker_{false};
  std::thread ticker_;  // WatchStatus intervals
};

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_LEARNER_SERVICE_H_

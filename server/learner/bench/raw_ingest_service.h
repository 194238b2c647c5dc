// The raw-gRPC baseline of the ingest benchmark: a ubsrl.v1.Learner service whose Connect
// does only what any service must with the same messages: it reads each one (gRPC decodes
// it into a reused ActorMessage), counts the batch's rows and acks it as the learner does
// (cumulative, one write in flight, later acks coalesced into the next write), after the
// handshake actors need (the given Experiment). No validation, queue, store or snapshots.
// The learner's ingest rate over this one's is the cost of everything the learner adds.
// Thread-safety: the counters may be read from any thread.
#ifndef UBSRL_SERVER_LEARNER_BENCH_RAW_INGEST_SERVICE_H_
#define UBSRL_SERVER_LEARNER_BENCH_RAW_INGEST_SERVICE_H_

#include <atomic>
#include <cstdint>

#include "ubsrl/v1/learner_service.grpc.pb.h"

namespace ubsrl::learner::bench {

class RawIngestService final : public v1::Learner::CallbackService {
 public:
  explicit RawIngestService(v1::Experiment experiment) : experiment_(std::move(experiment)) {}

  grpc::ServerBidiReactor<v1::ActorMessage, v1::LearnerMessage>* Connect(
      grpc::CallbackServerContext* context) override;

  int64_t transitions() const { return transitions_.load(std::memory_order_relaxed); }
  int64_t batches() const { return batches_.load(std::memory_order_relaxed); }
  int streams() const { return streams_.load(std::memory_order_relaxed); }  // hellos seen

 private:
  class Reactor;

  const v1::Experiment experiment_;
  std::atomic<int64_t> transitions_{0}, batches_{0};
  std::atomic<int> streams_{0};
};

}  // namespace ubsrl::learner::bench

#endif  // UBSRL_SERVER_LEARNER_BENCH_RAW_INGEST_SERVICE_H_

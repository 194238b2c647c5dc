// What the learner did with what actors sent, for status and metrics: counters written by the
// gRPC reactors and the learner thread, read by status. Relaxed atomics (counts only; no
// other memory is published through them). Each refused transition is counted under one
// reason (batch_validation.h RefusalReason).
#ifndef UBSRL_SERVER_LEARNER_INGEST_COUNTERS_H_
#define UBSRL_SERVER_LEARNER_INGEST_COUNTERS_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::learner {

class IngestCounters {
 public:
  static constexpr std::array<std::string_view, 10> kReasons = {
      "experiment", "epoch",    "shape",     "non_finite", "domain",
      "episode",    "sequence", "handshake", "message",    "other"};

  void Received(int64_t batches, int64_t transitions) {
    batches_received_.fetch_add(batches, std::memory_order_relaxed);
    transitions_received_.fetch_add(transitions, std::memory_order_relaxed);
  }
  void Stored(int64_t transitions) {
    transitions_stored_.fetch_add(transitions, std::memory_order_relaxed);
  }
  // Accepted but not stored: still queued, or accepted after, when the learner stopped
  // (acked); or waiting for room in the queue when its stream ended (not acked: the actor
  // resends it).
  void Discarded(int64_t transitions) {
    discarded_.fetch_add(transitions, std::memory_order_relaxed);
  }
  // On-policy: acted with an older parameter version than the rollout's, dropped.
  void Stale(int64_t transitions) { stale_.fetch_add(transitions, std::memory_order_relaxed); }
  void Duplicate(int64_t transitions) {
    duplicates_.fetch_add(transitions, std::memory_order_relaxed);
  }
  // `reason` outside kReasons counts as "other".
  void Refused(std::string_view reason, int64_t transitions) {
    size_t k = kReasons.size() - 1;
    for (size_t i = 0; i < kReasons.size(); ++i) {
      if (kReasons[i] == reason) k = i;
    }
    refused_[k].fetch_add(transitions, std::memory_order_relaxed);
  }

  int64_t transitions_stored() const { return transitions_stored_.load(std::memory_order_relaxed); }
  int64_t transitions_received() const {
    return transitions_received_.load(std::memory_order_relaxed);
  }

  void Fill(v1::IngestStatus* out) const {
    out->set_batches_received(batches_received_.load(std::memory_order_relaxed));
    out->set_transitions_received(transitions_received_.load(std::memory_order_relaxed));
    out->set_transitions_stored(transitions_stored_.load(std::memory_order_relaxed));
    out->set_duplicate_transitions(duplicates_.load(std::memory_order_relaxed));
    out->set_discarded_transitions(discarded_.load(std::memory_order_relaxed));
    out->set_stale_transitions(stale_.load(std::memory_order_relaxed));
    for (size_t i = 0; i < kReasons.size(); ++i) {
      const int64_t n = refused_[i].load(std::memory_order_relaxed);
      if (n > 0) (*out->mutable_refused_transitions())[std::string(kReasons[i])] = n;
    }
  }

 private:
  std::atomic<int64_t> batches_received_{0}, transitions_received_{0}, transitions_stored_{0},
      duplicates_{0}, discarded_{0}, stale_{0};
  std::array<std::atomic<int64_t>, kReasons.size()> refused_{};
};

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_INGEST_COUNTERS_H_

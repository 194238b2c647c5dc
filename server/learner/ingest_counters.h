// What the learner did with what actors sent, for status and metrics: counters written by the
// gRPC reactors and the learner thread, read by status. Atomics: counts only, ordered just
// so that a reader never sees an outcome of a transition it does not see received (Fill). Each
// refused transition is counted under one reason (batch_validation.h RefusalReason).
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
    transitions_stored_.fetch_add(transitions, std::memory_order_release);
  }
  // Accepted but not stored: still queued, or accepted after, when the learner stopped
  // (acked); or waiting for room in the queue when its stream ended (not acked: the actor
  // resends it).
  void Discarded(int64_t transitions) {
    discarded_.fetch_add(transitions, std::memory_order_release);
  }
  // On-policy: acted with another parameter version than the rollout's, dropped.
  void Stale(int64_t transitions) { stale_.fetch_add(transitions, std::memory_order_release); }
  void Duplicate(int64_t transitions) {
    duplicates_.fetch_add(transitions, std::memory_order_release);
  }
  // `reason` outside kReasons counts as "other".
  void Refused(std::string_view reason, int64_t transitions) {
    size_t k = kReasons.size() - 1;
    for (size_t i = 0; i < kReasons.size(); ++i) {
      if (kReasons[i] == reason) k = i;
    }
    refused_[k].fetch_add(transitions, std::memory_order_release);
  }

  int64_t transitions_stored() const { return transitions_stored_.load(std::memory_order_relaxed); }
  int64_t transitions_received() const {
    return transitions_received_.load(std::memory_order_relaxed);
  }

  // The outcomes are read before the received counts, so that received >= stored +
  // duplicates + refused + discarded + stale in every snapshot (a transition is counted
  // received before any outcome; acquire pairs with the outcome counters' release).
  void Fill(v1::IngestStatus* out) const {
    out->set_transitions_stored(transitions_stored_.load(std::memory_order_acquire));
    out->set_duplicate_transitions(duplicates_.load(std::memory_order_acquire));
    out->set_discarded_transitions(discarded_.load(std::memory_order_acquire));
    out->set_stale_transitions(stale_.load(std::memory_order_acquire));
    for (size_t i = 0; i < kReasons.size(); ++i) {
      const int64_t n = refused_[i].load(std::memory_order_acquire);
      if (n > 0) (*out->mutable_refused_transitions())[std::string(kReasons[i])] = n;
    }
    out->set_batches_received(batches_received_.load(std::memory_order_relaxed));
    out->set_transitions_received(transitions_received_.load(std::memory_order_relaxed));
  }

 private:
  std::atomic<int64_t> batches_received_{0}, transitions_received_{0}, transitions_stored_{0},
      duplicates_{0}, discarded_{0}, stale_{0};
  std::array<std::atomic<int64_t>, kReasons.size()> refused_{};
};

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_INGEST_COUNTERS_H_

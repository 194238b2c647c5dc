// The sealed batches the learner has not acked yet, oldest first, bounded. Delivery contract
// (learner_service.proto): acks are cumulative, so AckThrough(s) forgets every batch with
// sequence <= s; after a reconnect the learner's Experiment.acked_sequence is acked the same
// way and the rest is resent in sequence order (MarkAllUnsent, then NextUnsent/MarkSent).
// Push() on a full buffer drops the oldest batch and counts it: the actor only lets that
// happen while disconnected (while connected it stops stepping instead, actor.h).
// Forgotten batches go back to the pool. A fixed ring: no allocation after construction.
// Not thread-safe: the stepping thread owns it.
#ifndef UBSRL_ACTORS_UNACKED_BUFFER_H_
#define UBSRL_ACTORS_UNACKED_BUFFER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "actors/batch_pool.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {

class UnackedBuffer {
 public:
  // `capacity` >= 1 batches; `pool` outlives the buffer.
  UnackedBuffer(int capacity, BatchPool* pool);

  // Appends a sealed batch, its sequence above every held one (CHECKed). When full, first
  // drops the oldest batch (sent or not); returns the transitions so dropped (0 normally).
  int64_t Push(std::unique_ptr<v1::ActorMessage> batch);
  // Forgets every batch with sequence <= `sequence`; returns how many it forgot.
  int AckThrough(uint64_t sequence);

  // The oldest batch not yet written on the current stream, or null.
  const v1::ActorMessage* NextUnsent() const;
  // NextUnsent() was written.
  void MarkSent();
  // A new stream: every held batch is to be written again, oldest first.
  void MarkAllUnsent() { sent_ = 0; }

  int size() const { return size_; }
  int capacity() const { return static_cast<int>(ring_.size()); }
  int free() const { return capacity() - size_; }
  bool full() const { return size_ == capacity(); }
  bool empty() const { return size_ == 0; }
  int unsent() const { return size_ - sent_; }
  // The highest sequence ever pushed (0: none).
  uint64_t last_sequence() const { return last_sequence_; }
  // The oldest held batch's sequence (empty(): 0).
  uint64_t oldest_sequence() const { return empty() ? 0 : At(0).sequence(); }
  int64_t dropped_batches() const { return dropped_batches_; }
  int64_t dropped_transitions() const { return dropped_transitions_; }

 private:
  const v1::TransitionBatch& At(int i) const { return ring_[Slot(i)]->batch(); }
  int Slot(int i) const { return (head_ + i) % capacity(); }
  void PopOldest();

  BatchPool* pool_;
  std::vector<std::unique_ptr<v1::ActorMessage>> ring_;
  int head_ = 0, size_ = 0;
  int sent_ = 0;  // the oldest sent_ held batches were written on the current stream
  uint64_t last_sequence_ = 0;
  int64_t dropped_batches_ = 0, dropped_transitions_ = 0;
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_UNACKED_BUFFER_H_

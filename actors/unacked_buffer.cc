#include "actors/unacked_buffer.h"

#include <utility>

#include "common/check.h"

namespace ubsrl::actor {

UnackedBuffer::UnackedBuffer(int capacity, BatchPool* pool) : pool_(pool) {
  UBSRL_CHECK(capacity >= 1, "unacked buffer capacity");
  ring_.resize(capacity);
}

int64_t UnackedBuffer::Push(std::unique_ptr<v1::ActorMessage> batch) {
  const uint64_t sequence = batch->batch().sequence();
  UBSRL_CHECK(sequence > last_sequence_, "batches are pushed in sequence order");
  int64_t dropped = 0;
  if (full()) {
    dropped = At(0).count();
    ++dropped_batches_;
    dropped_transitions_ += dropped;
    PopOldest();
  }
  ring_[Slot(size_)] = std::move(batch);
  ++size_;
  last_sequence_ = sequence;
  return dropped;
}

int UnackedBuffer::AckThrough(uint64_t sequence) {
  int forgotten = 0;
  while (size_ > 0 && At(0).sequence() <= sequence) {
    PopOldest();
    ++forgotten;
  }
  return forgotten;
}

const v1::ActorMessage* UnackedBuffer::NextUnsent() const {
  return sent_ < size_ ? ring_[Slot(sent_)].get() : nullptr;
}

void UnackedBuffer::MarkSent() {
  UBSRL_CHECK(sent_ < size_, "nothing unsent");
  ++sent_;
}

void UnackedBuffer::PopOldest() {
  pool_->Give(std::move(ring_[head_]));
  head_ = (head_ + 1) % capacity();
  --size_;
  if (sent_ > 0) --sent_;
}

}  // namespace ubsrl::actor

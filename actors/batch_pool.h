// The free list of batch messages: every ActorMessage holding a TransitionBatch the actor
// ever builds comes from here and returns here once acked or dropped, so that in steady state
// building, sending and forgetting batches allocates nothing (the rows string keeps its
// capacity, the episode list its cleared elements). At most `max_batches` exist: the unacked
// buffer's bound plus the open batch. Not thread-safe: the stepping thread owns it.
#ifndef UBSRL_ACTORS_BATCH_POOL_H_
#define UBSRL_ACTORS_BATCH_POOL_H_

#include <memory>
#include <vector>

#include "common/check.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {

class BatchPool {
 public:
  // Batches of up to `max_rows` rows of `width` floats; at most `max_batches` at once.
  BatchPool(int width, int max_rows, int max_batches)
      : row_bytes_(static_cast<size_t>(width) * sizeof(float)),
        max_rows_(max_rows),
        max_batches_(max_batches) {
    free_.reserve(max_batches);
  }

  // An empty batch message (kind = batch) whose rows string holds max_rows rows without
  // growing. Allocates only while fewer than max_batches were ever made (CHECKed bound).
  std::unique_ptr<v1::ActorMessage> Take() {
    if (!free_.empty()) {
      std::unique_ptr<v1::ActorMessage> m = std::move(free_.back());
      free_.pop_back();
      return m;
    }
    UBSRL_CHECK(made_ < max_batches_, "more batches in use than the pool's bound");
    ++made_;
    auto m = std::make_unique<v1::ActorMessage>();
    m->mutable_batch()->mutable_rows()->reserve(row_bytes_ * max_rows_);
    return m;
  }

  // Returns a batch for reuse: its fields are cleared, its buffers kept.
  void Give(std::unique_ptr<v1::ActorMessage> m) {
    m->mutable_batch()->Clear();
    free_.push_back(std::move(m));
  }

  int made() const { return made_; }

 private:
  size_t row_bytes_;
  int max_rows_, max_batches_;
  int made_ = 0;
  std::vector<std::unique_ptr<v1::ActorMessage>> free_;
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_BATCH_POOL_H_

// Packs transition rows into TransitionBatch messages (proto/ubsrl/v1/learner_service.proto)
// by size and age: a batch is sealed when it holds max_rows rows (Add returns it) or when its
// first row is max_age old (Due(), then Seal()). Sealed batches are numbered 1, 2, 3, ... in
// sealing order (the sequence space of one stream epoch). An episode end travels in the batch
// that holds the episode's last row: Add() takes the row and its EpisodeEnd together.
// A batch holds the rows of one policy version (its policy_version): Seal() the open batch
// before adding rows another version chose (CHECKed).
// Rows are copied into the batch's reserved rows string: no allocation once the pool is warm.
// Not thread-safe: the stepping thread owns it.
#ifndef UBSRL_ACTORS_BATCHER_H_
#define UBSRL_ACTORS_BATCHER_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "actors/batch_pool.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {

using Clock = std::chrono::steady_clock;

struct BatcherOptions {
  std::string experiment_id;
  uint64_t stream_epoch = 0;
  int width = 0;  // floats per row
  int max_rows = 256;
  Clock::duration max_age = std::chrono::milliseconds(50);
};

class Batcher {
 public:
  // `pool` outlives the batcher; its batches hold at least options.max_rows rows.
  Batcher(const BatcherOptions& options, BatchPool* pool);

  // Appends `row` (width floats, chosen by snapshot `policy_version`) and, when that row
  // ended an episode, `episode`. Returns the sealed batch when the row filled it, else null.
  std::unique_ptr<v1::ActorMessage> Add(std::span<const float> row, const v1::EpisodeEnd* episode,
                                        uint64_t policy_version, Clock::time_point now);
  // The open batch is not empty and its first row was added max_age or more before `now`.
  bool Due(Clock::time_point now) const;
  // Seals the open batch (not empty, CHECKed) with the next sequence number.
  std::unique_ptr<v1::ActorMessage> Seal();

  // Batches that adding `rows` more rows would seal (size trigger only).
  int SealsAfter(int rows) const { return (open_rows_ + rows) / options_.max_rows; }
  int open_rows() const { return open_rows_; }
  uint64_t open_version() const { return open_version_; }
  uint64_t last_sequence() const { return sequence_; }
  int max_rows() const { return options_.max_rows; }

 private:
  BatcherOptions options_;
  BatchPool* pool_;
  std::unique_ptr<v1::ActorMessage> open_;
  int open_rows_ = 0;
  uint64_t open_version_ = 0;
  Clock::time_point open_since_;
  uint64_t sequence_ = 0;
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_BATCHER_H_

// Where PrioritizedReplay::Sample() writes one batch. The caller owns the memory: either its
// own arrays (e.g. a row-major Eigen matrix for `rows`) behind a SampleOutput of spans, or a
// SampleBatch that allocates them once.
#ifndef UBSRL_SERVER_REPLAY_SAMPLE_BATCH_H_
#define UBSRL_SERVER_REPLAY_SAMPLE_BATCH_H_

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/check.h"

namespace ubsrl::replay {

// The n-th row ever inserted into a store has id n - 1. An id names one insertion, so it goes
// stale when its slot is overwritten (slot = id % capacity, generation = id / capacity).
using ItemId = uint64_t;

// Views of caller memory for a batch of B = ids.size() samples: ids and weights hold B
// entries, rows B * row_width floats, row-major (sample b at [b * row_width, (b+1) * row_width)).
struct SampleOutput {
  std::span<ItemId> ids;
  std::span<float> weights;
  std::span<float> rows;
};

// Owns the three arrays of a fixed (batch, row_width) sample. Allocates only in the
// constructor; reuse one per learner thread. Not thread-safe.
class SampleBatch {
 public:
  SampleBatch(size_t batch, size_t row_width)
      : row_width_(row_width), ids_(batch), weights_(batch), rows_(batch * row_width) {}

  size_t size() const { return ids_.size(); }
  size_t row_width() const { return row_width_; }
  SampleOutput output() { return {ids_, weights_, rows_}; }

  std::span<const ItemId> ids() const { return ids_; }
  std::span<const float> weights() const { return weights_; }
  // Sample b's row. b < size() (CHECKed).
  std::span<const float> row(size_t b) const {
    UBSRL_CHECK(b < size(), "SampleBatch::row index out of range");
    return std::span<const float>(rows_).subspan(b * row_width_, row_width_);
  }

 private:
  size_t row_width_;
  std::vector<ItemId> ids_;
  std::vector<float> weights_;
  std::vector<float> rows_;
};

}  // namespace ubsrl::replay

#endif  // UBSRL_SERVER_REPLAY_SAMPLE_BATCH_H_

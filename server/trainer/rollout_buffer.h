// The rows of one on-policy rollout (common/algo/rollout.h), linked into trajectories as they
// arrive: row t's successor is the later row whose state s equals row t's next state s'
// bit for bit (the acting loop copies s' into the next row's s), so neither an env index nor
// an episode flag is needed, and rows of many envs or actors may interleave in any order.
// A terminal row (done) has no successor; a timeout's next row starts from a reset state, so
// it does not match either.
// Not thread-safe (the learning loop's owner). Allocation only in the constructor.
#ifndef UBSRL_SERVER_TRAINER_ROLLOUT_BUFFER_H_
#define UBSRL_SERVER_TRAINER_ROLLOUT_BUFFER_H_

#include <cstdint>
#include <span>
#include <vector>

#include "common/algo/rollout.h"
#include "common/algo/transition.h"
#include "common/nn/eigen_types.h"

namespace ubsrl::trainer {

class RolloutBuffer {
 public:
  // `layout` must outlive the buffer; capacity >= 1 rows.
  RolloutBuffer(const algo::TransitionLayout& layout, int64_t capacity);

  // Appends one packed row (layout.width floats) and links it to its predecessor. The
  // buffer must not be full (CHECKed). O(state size) expected.
  void Insert(std::span<const float> row);

  bool full() const { return size_ == capacity_; }
  int64_t size() const { return size_; }
  int64_t capacity() const { return capacity_; }
  // The rows so far, valid until the next Insert() or Clear().
  algo::Rollout View() const;
  void Clear();

 private:
  uint64_t Hash(const float* values) const;  // of layout.dims.state floats
  const float* Column(int64_t k) const { return rows_.data() + k * layout_->width; }

  const algo::TransitionLayout* layout_;
  int64_t capacity_;
  int64_t size_ = 0;
  nn::Matrix rows_;     // width x capacity, one row per column
  nn::Vector weights_;  // ones
  std::vector<int32_t> successor_;
  // Open addressing (linear probing, load <= 1/2): rows still waiting for their successor,
  // keyed by the hash of their next state. Entries are never removed within a rollout.
  std::vector<int32_t> table_;
  uint64_t mask_;
};

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_ROLLOUT_BUFFER_H_

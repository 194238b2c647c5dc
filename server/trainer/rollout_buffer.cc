#include "server/trainer/rollout_buffer.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "common/check.h"

namespace ubsrl::trainer {

RolloutBuffer::RolloutBuffer(const algo::TransitionLayout& layout, int64_t capacity)
    : layout_(&layout), capacity_(capacity) {
  UBSRL_CHECK(capacity >= 1 && capacity <= INT32_MAX / 2, "RolloutBuffer: capacity");
  rows_.resize(layout.width, capacity);
  weights_.setOnes(capacity);
  successor_.assign(capacity, -1);
  const uint64_t slots = std::bit_ceil(static_cast<uint64_t>(2 * capacity));
  table_.assign(slots, -1);
  mask_ = slots - 1;
}

uint64_t RolloutBuffer::Hash(const float* values) const {
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the floats' bytes
  const auto* bytes = reinterpret_cast<const unsigned char*>(values);
  for (size_t k = 0; k < sizeof(float) * layout_->dims.state; ++k) {
    h = (h ^ bytes[k]) * 1099511628211ull;
  }
  return h;
}

void RolloutBuffer::Insert(std::span<const float> row) {
  UBSRL_CHECK(!full(), "RolloutBuffer::Insert: the rollout is full");
  UBSRL_CHECK(static_cast<int>(row.size()) == layout_->width, "RolloutBuffer::Insert: row width");
  const int64_t t = size_++;
  float* column = rows_.data() + t * layout_->width;
  std::copy(row.begin(), row.end(), column);
  successor_[t] = -1;
  const size_t state_bytes = sizeof(float) * layout_->dims.state;
  // The predecessor: a waiting row whose s' is this row's s.
  const float* state = column + layout_->state;
  for (uint64_t slot = Hash(state) & mask_; table_[slot] >= 0; slot = (slot + 1) & mask_) {
    const int32_t k = table_[slot];
    if (successor_[k] < 0 &&
        std::memcmp(Column(k) + layout_->next_state, state, state_bytes) == 0) {
      successor_[k] = static_cast<int32_t>(t);
      break;
    }
  }
  if (column[layout_->done] != 0.0f) return;  // a terminal row has no successor
  uint64_t slot = Hash(column + layout_->next_state) & mask_;
  while (table_[slot] >= 0) slot = (slot + 1) & mask_;
  table_[slot] = static_cast<int32_t>(t);
}

algo::Rollout RolloutBuffer::View() const {
  return {.batch = {.layout = layout_,
                    .data = nn::ConstMatrixMap(rows_.data(), layout_->width, size_),
                    .weights = nn::ConstVectorMap(weights_.data(), size_)},
          .successor = std::span<const int32_t>(successor_.data(), size_)};
}

void RolloutBuffer::Clear() {
  size_ = 0;
  std::fill(table_.begin(), table_.end(), -1);
}

}  // namespace ubsrl::trainer

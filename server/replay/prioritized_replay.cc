#include "server/replay/prioritized_replay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "absl/strings/str_format.h"
#include "common/check.h"
#include "common/status.h"

namespace ubsrl::replay {

absl::StatusOr<std::unique_ptr<PrioritizedReplay>> PrioritizedReplay::Create(
    const ReplayConfig& config, size_t row_width) {
  UBSRL_RETURN_IF_ERROR(config.Validate());
  if (row_width == 0) return absl::InvalidArgumentError("replay row_width must be > 0, got 0");
  if (config.capacity > std::numeric_limits<size_t>::max() / sizeof(float) / row_width) {
    return absl::InvalidArgumentError(
        absl::StrFormat("replay capacity %d * row_width %d overflows", config.capacity, row_width));
  }
  return std::unique_ptr<PrioritizedReplay>(new PrioritizedReplay(config, row_width));
}

double PrioritizedReplay::BytesFor(double capacity, double row_width) {
  return capacity * (row_width * sizeof(float) + sizeof(ItemId)) + SumTree::BytesFor(capacity);
}

PrioritizedReplay::PrioritizedReplay(const ReplayConfig& config, size_t row_width)
    : config_(config),
      row_width_(row_width),
      rows_(std::make_unique_for_overwrite<float[]>(config.capacity * row_width)),
      slot_ids_(std::make_unique_for_overwrite<ItemId[]>(config.capacity)),
      tree_(config.capacity) {
  std::fill_n(slot_ids_.get(), config_.capacity, kNoItem);
}

double PrioritizedReplay::PriorityOf(float td_error) const {
  return std::pow(std::fabs(static_cast<double>(td_error)) + config_.eps, config_.alpha);
}

absl::StatusOr<ItemId> PrioritizedReplay::Insert(std::span<const float> row,
                                                 std::optional<float> td_error) {
  if (row.size() != row_width_) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "replay row has %d floats, the store's row_width is %d", row.size(), row_width_));
  }
  double priority;
  if (td_error.has_value()) {
    priority = PriorityOf(*td_error);
    if (!std::isfinite(priority)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("replay insert: TD error %g gives priority %g", *td_error, priority));
    }
  } else {
    priority = tree_.Max() > 0.0 ? tree_.Max() : 1.0;
  }
  const size_t slot = next_slot_;
  const ItemId id = total_inserts_;
  std::memcpy(rows_.get() + slot * row_width_, row.data(), row_width_ * sizeof(float));
  slot_ids_[slot] = id;
  tree_.Set(slot, priority);
  ++total_inserts_;
  next_slot_ = slot + 1 == config_.capacity ? 0 : slot + 1;
  size_ = std::min(size_ + 1, config_.capacity);
  return id;
}

absl::Status PrioritizedReplay::Sample(double beta, Rng& rng, const SampleOutput& out) const {
  const size_t batch = out.ids.size();
  if (batch == 0) return absl::InvalidArgumentError("replay sample: batch size is 0");
  if (out.weights.size() != batch || out.rows.size() != batch * row_width_) {
    return absl::InvalidArgumentError(
        absl::StrFormat("replay sample: %d ids need %d weights and %d row floats, got %d and %d",
                        batch, batch, batch * row_width_, out.weights.size(), out.rows.size()));
  }
  if (!(beta >= 0.0 && beta <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("replay sample: beta must be in [0, 1], got %g", beta));
  }
  if (batch > size_) {
    return absl::FailedPreconditionError(
        absl::StrFormat("replay sample: batch %d exceeds the %d items stored", batch, size_));
  }
  const double total = tree_.Total();
  if (!(total > 0.0) || !std::isfinite(total)) {
    return absl::FailedPreconditionError(
        absl::StrFormat("replay sample: total priority is %g", total));
  }

  const double segment = total / static_cast<double>(batch);
  double min_priority = std::numeric_limits<double>::infinity();
  for (size_t b = 0; b < batch; ++b) {
    const size_t slot = tree_.Find(segment * (static_cast<double>(b) + rng.Uniform()));
    min_priority = std::min(min_priority, tree_.Get(slot));
    out.ids[b] = slot_ids_[slot];
    std::memcpy(out.rows.data() + b * row_width_, rows_.get() + slot * row_width_,
                row_width_ * sizeof(float));
  }
  // w_b / max_j w_j = (N P_b)^-beta / (N P_min)^-beta = (p_min / p_b)^beta.
  for (size_t b = 0; b < batch; ++b) {
    const double priority = tree_.Get(SlotOf(out.ids[b]));
    out.weights[b] = static_cast<float>(std::pow(min_priority / priority, beta));
  }
  return absl::OkStatus();
}

absl::StatusOr<size_t> PrioritizedReplay::UpdatePriorities(std::span<const ItemId> ids,
                                                           std::span<const float> td_errors) {
  if (ids.size() != td_errors.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("replay update: %d ids but %d TD errors", ids.size(), td_errors.size()));
  }
  for (size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] >= total_inserts_) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "replay update: id %d was never issued (%d inserts so far)", ids[k], total_inserts_));
    }
    if (!std::isfinite(PriorityOf(td_errors[k]))) {
      return absl::InvalidArgumentError(
          absl::StrFormat("replay update: TD error %g for id %d gives a non-finite priority",
                          td_errors[k], ids[k]));
    }
  }
  size_t updated = 0;
  for (size_t k = 0; k < ids.size(); ++k) {
    if (!Contains(ids[k])) continue;
    tree_.Set(SlotOf(ids[k]), PriorityOf(td_errors[k]));
    ++updated;
  }
  return updated;
}

bool PrioritizedReplay::Contains(ItemId id) const {
  return id < total_inserts_ && slot_ids_[SlotOf(id)] == id;
}

double PrioritizedReplay::Priority(ItemId id) const {
  UBSRL_CHECK(Contains(id), "PrioritizedReplay::Priority of an item not stored");
  return tree_.Get(SlotOf(id));
}

std::span<const float> PrioritizedReplay::Row(ItemId id) const {
  UBSRL_CHECK(Contains(id), "PrioritizedReplay::Row of an item not stored");
  return {rows_.get() + SlotOf(id) * row_width_, row_width_};
}

void PrioritizedReplay::Reset() {
  std::fill_n(slot_ids_.get(), config_.capacity, kNoItem);
  tree_.Clear();
  size_ = 0;
  next_slot_ = 0;
  total_inserts_ = 0;
}

}  // namespace ubsrl::replay

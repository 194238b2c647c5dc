#include "actors/batcher.h"

#include <bit>
#include <utility>

#include "common/check.h"

namespace ubsrl::actor {

// The wire format is little-endian float32 (learner_service.proto); rows are copied as is.
static_assert(std::endian::native == std::endian::little, "rows are sent in host byte order");

Batcher::Batcher(const BatcherOptions& options, BatchPool* pool) : options_(options), pool_(pool) {
  UBSRL_CHECK(options_.width > 0 && options_.max_rows > 0, "batcher sizes");
}

std::unique_ptr<v1::ActorMessage> Batcher::Add(std::span<const float> row,
                                               const v1::EpisodeEnd* episode,
                                               uint64_t policy_version, Clock::time_point now) {
  UBSRL_CHECK(static_cast<int>(row.size()) == options_.width, "row width");
  if (open_ == nullptr) open_ = pool_->Take();
  if (open_rows_ == 0) {
    open_version_ = policy_version;
    open_since_ = now;
  }
  UBSRL_CHECK(policy_version == open_version_, "seal the batch before a new policy version");
  v1::TransitionBatch* batch = open_->mutable_batch();
  batch->mutable_rows()->append(reinterpret_cast<const char*>(row.data()),
                                row.size() * sizeof(float));
  if (episode != nullptr) {
    v1::EpisodeEnd* end = batch->add_episodes();
    *end = *episode;
    end->set_row(open_rows_);
  }
  ++open_rows_;
  if (open_rows_ < options_.max_rows) return nullptr;
  return Seal();
}

bool Batcher::Due(Clock::time_point now) const {
  return open_rows_ > 0 && now - open_since_ >= options_.max_age;
}

std::unique_ptr<v1::ActorMessage> Batcher::Seal() {
  UBSRL_CHECK(open_rows_ > 0, "sealing an empty batch");
  v1::TransitionBatch* batch = open_->mutable_batch();
  batch->set_experiment_id(options_.experiment_id);
  batch->set_stream_epoch(options_.stream_epoch);
  batch->set_sequence(++sequence_);
  batch->set_policy_version(open_version_);
  batch->set_width(options_.width);
  batch->set_count(open_rows_);
  open_rows_ = 0;
  return std::move(open_);
}

}  // namespace ubsrl::actor

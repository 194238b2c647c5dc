#include "server/trainer/store_learner.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "common/check.h"
#include "common/status.h"

namespace ubsrl::trainer {

namespace {

// "safe store: ..." / "unsafe store: ..." (the context string is only built on an error).
absl::Status Prefixed(StoreKind kind, const absl::Status& status) {
  if (status.ok()) return status;
  return WithContext(absl::StrCat(StoreName(kind), " store"), status);
}

}  // namespace

const char* StoreName(StoreKind kind) { return kind == StoreKind::kSafe ? "safe" : "unsafe"; }

absl::StatusOr<std::unique_ptr<StoreLearner>> StoreLearner::Create(
    StoreKind kind, const proto::ReplayConfig& replay, int batch_size,
    const algo::TransitionLayout& layout, uint64_t beta_anneal_steps) {
  replay::ReplayConfig config;
  config.capacity = static_cast<size_t>(std::max<int64_t>(replay.capacity(), 0));
  config.batch_size = static_cast<size_t>(std::max(batch_size, 0));
  config.alpha = replay.alpha();
  config.beta0 = replay.beta0();
  config.beta_anneal_steps = beta_anneal_steps;
  config.eps = replay.eps();
  auto store = replay::PrioritizedReplay::Create(config, static_cast<size_t>(layout.width));
  if (!store.ok()) return Prefixed(kind, store.status());
  return std::unique_ptr<StoreLearner>(
      new StoreLearner(kind, *std::move(store), batch_size, layout, replay::BetaSchedule(config)));
}

StoreLearner::StoreLearner(StoreKind kind, std::unique_ptr<replay::PrioritizedReplay> replay,
                           int batch_size, const algo::TransitionLayout& layout,
                           const replay::BetaSchedule& beta)
    : kind_(kind),
      replay_(std::move(replay)),
      batch_size_(batch_size),
      layout_(&layout),
      beta_(beta),
      ids_(batch_size),
      weights_(batch_size),
      rows_(static_cast<size_t>(batch_size) * layout.width),
      priorities_(batch_size) {}

absl::Status StoreLearner::Insert(std::span<const float> row, std::optional<float> td_error) {
  return Prefixed(kind_, replay_->Insert(row, td_error).status());
}

absl::StatusOr<bool> StoreLearner::TrainStep(algo::Algorithm& algorithm, uint64_t schedule_step,
                                             Rng& rng) {
  UBSRL_ASSIGN_OR_RETURN(const algo::Batch* batch, Sample(schedule_step, rng));
  if (batch == nullptr) return false;
  if (kind_ == StoreKind::kSafe) {
    algorithm.UpdateSafe(*batch, priorities_, rng);
  } else {
    algorithm.UpdateUnsafe(*batch, priorities_, rng);
  }
  UBSRL_RETURN_IF_ERROR(Commit());
  return true;
}

absl::StatusOr<const algo::Batch*> StoreLearner::Sample(uint64_t schedule_step, Rng& rng) {
  batch_.reset();
  if (!ready()) return nullptr;
  UBSRL_RETURN_IF_ERROR(
      Prefixed(kind_, replay_->Sample(beta_.At(schedule_step), rng, {ids_, weights_, rows_})));
  std::fill(priorities_.begin(), priorities_.end(), 0.0f);
  batch_.emplace(algo::Batch{layout_, nn::ConstMatrixMap(rows_.data(), layout_->width, batch_size_),
                             nn::ConstVectorMap(weights_.data(), batch_size_)});
  return &*batch_;
}

absl::Status StoreLearner::Save(const std::string& path) const {
  return Prefixed(kind_, replay_->Save(path));
}

absl::Status StoreLearner::Load(const std::string& path) {
  return Prefixed(kind_, replay_->Load(path));
}

absl::Status StoreLearner::Commit() {
  UBSRL_CHECK(batch_.has_value(), "StoreLearner::Commit() without a sampled batch");
  batch_.reset();
  UBSRL_RETURN_IF_ERROR(Prefixed(kind_, replay_->UpdatePriorities(ids_, priorities_).status()));
  ++updates_;
  return absl::OkStatus();
}

}  // namespace ubsrl::trainer

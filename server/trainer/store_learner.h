// One replay store and the learner step that trains on it (docs/design.md §3: each store has one
// owner that inserts, samples, trains and writes back priorities). The safe store U_S feeds
// Algorithm::UpdateSafe (critic TD errors), the unsafe store U_D feeds UpdateUnsafe
// (Lyapunov TD errors). The one-process trainer and the learner service share this loop.
// Not thread-safe (single owner). Allocation only in Create().
#ifndef UBSRL_SERVER_TRAINER_STORE_LEARNER_H_
#define UBSRL_SERVER_TRAINER_STORE_LEARNER_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/algo/algorithm.h"
#include "common/rng.h"
#include "server/replay/beta_schedule.h"
#include "server/replay/prioritized_replay.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::trainer {

enum class StoreKind { kSafe, kUnsafe };
const char* StoreName(StoreKind kind);  // "safe" | "unsafe"

class StoreLearner {
 public:
  // A store of rows of `layout` (which must outlive the learner) configured by `replay`,
  // sampling `batch_size` rows per step with beta annealed from replay.beta0 to 1 over
  // `beta_anneal_steps` schedule steps (see TrainStep). InvalidArgument naming the field of a
  // bad replay config.
  static absl::StatusOr<std::unique_ptr<StoreLearner>> Create(StoreKind kind,
                                                              const proto::ReplayConfig& replay,
                                                              int batch_size,
                                                              const algo::TransitionLayout& layout,
                                                              uint64_t beta_anneal_steps);

  // Adds one packed transition (layout.width floats) with the store's max priority, or with
  // the priority of `td_error` (|td_error| + eps)^alpha when given (an actor's, Ape-X style).
  absl::Status Insert(std::span<const float> row, std::optional<float> td_error = std::nullopt);

  // Whether the store holds a full batch.
  bool ready() const { return replay_->size() >= static_cast<size_t>(batch_size_); }

  // When ready(): samples a batch at beta = schedule(schedule_step), runs the algorithm's
  // update of this store's kind on it and stores the new |TD error| priorities. Returns
  // whether an update ran. O(batch * (row width + log capacity)) plus the update.
  absl::StatusOr<bool> TrainStep(algo::Algorithm& algorithm, uint64_t schedule_step, Rng& rng);

  // TrainStep in two halves, for a round that updates on both stores at once
  // (Algorithm::UpdateRound): Sample() draws the batch (nullptr when not ready), the caller
  // writes its new priorities into priorities(), Commit() stores them. The batch stays valid
  // until the next Sample() or Commit().
  absl::StatusOr<const algo::Batch*> Sample(uint64_t schedule_step, Rng& rng);
  std::span<float> priorities() { return priorities_; }
  absl::Status Commit();

  // The store's contents to `path` and back (replay::PrioritizedReplay::Save / Load), errors
  // prefixed with the store's name.
  absl::Status Save(const std::string& path) const;
  absl::Status Load(const std::string& path);

  StoreKind kind() const { return kind_; }
  const replay::PrioritizedReplay& replay() const { return *replay_; }
  int64_t updates() const { return updates_; }

 private:
  StoreLearner(StoreKind kind, std::unique_ptr<replay::PrioritizedReplay> replay, int batch_size,
               const algo::TransitionLayout& layout, const replay::BetaSchedule& beta);

  StoreKind kind_;
  std::unique_ptr<replay::PrioritizedReplay> replay_;
  int batch_size_;
  const algo::TransitionLayout* layout_;
  replay::BetaSchedule beta_;
  // One sampled batch: rows are row-major B x width, i.e. the width x B column-major matrix
  // of algo::Batch.
  std::vector<replay::ItemId> ids_;
  std::vector<float> weights_, rows_, priorities_;
  std::optional<algo::Batch> batch_;  // the last Sample()'s, over rows_ and weights_
  int64_t updates_ = 0;
};

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_STORE_LEARNER_H_

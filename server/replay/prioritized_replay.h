// Proportional prioritized experience replay (Schaul et al. 2016), the store behind both
// UBSRL replay buffers: the safe store U_S (critic TD errors) and the unsafe store U_D
// (Lyapunov TD errors), docs/design.md §4.
//
// Rows are fixed-width float vectors (one flattened transition; the width is given at
// construction) in one contiguous ring buffer of `capacity` rows, allocated once by Create();
// when full, an insert overwrites the oldest row (FIFO). Item i is drawn with probability
// P(i) = p_i / sum_j p_j, p_i = (|delta_i| + eps)^alpha, through a SumTree.
//
//   - Insert: a new item gets the largest priority currently stored (Schaul Alg. 1; 1.0 in an
//     empty store), unless the actor computed its TD error (Ape-X), which is then used.
//   - Sample: stratified, as in Schaul Appendix B.2.1: [0, total) is cut into B equal
//     segments and one prefix is drawn uniformly in each. Importance weights are
//     w_i = (N * P(i))^-beta / max_j w_j with the max over the sampled batch (Schaul's
//     Algorithm 1 and his code; OpenAI Baselines normalises over the whole store instead).
//     N and the total cancel, so w_i = (p_min / p_i)^beta with p_min the smallest sampled p.
//   - UpdatePriorities: the learner's new TD errors for sampled ids. An id whose slot was
//     overwritten since it was sampled is skipped (the id is a per-slot insertion stamp).
//
// alpha = 0 makes every p_i = 1: uniform replay with all weights 1.
//
// Memory: capacity * (4 * row_width + 8) bytes plus the SumTree (32 * bit_ceil(capacity));
// about 650 MB at capacity 1e6, width 150. Row pages are touched only when first written.
// Allocation: only in Create(), Save() and Load(); Insert, Sample and UpdatePriorities never
// touch the heap on success (tested by counting operator new).
// Thread-safety: none, by design. The owner thread (the store's learner) is the only caller
// (docs/design.md §3, single-writer principle); other threads hand it data through queues.
#ifndef UBSRL_SERVER_REPLAY_PRIORITIZED_REPLAY_H_
#define UBSRL_SERVER_REPLAY_PRIORITIZED_REPLAY_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/rng.h"
#include "server/replay/replay_config.h"
#include "server/replay/sample_batch.h"
#include "server/replay/sum_tree.h"

namespace ubsrl::replay {

class PrioritizedReplay {
 public:
  // A store for rows of `row_width` floats. InvalidArgument when config.Validate() fails,
  // row_width is 0 or capacity * row_width overflows.
  static absl::StatusOr<std::unique_ptr<PrioritizedReplay>> Create(const ReplayConfig& config,
                                                                   size_t row_width);

  // The bytes Create() allocates for `capacity` rows of `row_width` floats (rows, ids and
  // the sum-tree), in double so that absurd sizes do not overflow.
  static double BytesFor(double capacity, double row_width);

  PrioritizedReplay(const PrioritizedReplay&) = delete;
  PrioritizedReplay& operator=(const PrioritizedReplay&) = delete;

  // Copies `row` into the next slot (overwriting the oldest row when full) and returns its id.
  // Priority: (|td_error| + eps)^alpha when td_error is given, else the current MaxPriority()
  // (taken before the overwrite; 1.0 when the store is empty). Rows are copied verbatim:
  // finiteness is checked at ingestion (docs/design.md §3). InvalidArgument on a row of the wrong
  // width or a non-finite td_error/priority. O(row_width + log capacity).
  absl::StatusOr<ItemId> Insert(std::span<const float> row,
                                std::optional<float> td_error = std::nullopt);

  // Draws B = out.ids.size() items by stratified sampling and writes their ids, importance
  // weights (see above; in [0, 1], the largest is 1) and rows into `out`. beta in [0, 1].
  // InvalidArgument on bad spans or beta; FailedPrecondition when B > size() or the total
  // priority is not positive and finite. An item may appear more than once.
  // O(B * (log capacity + row_width)).
  absl::Status Sample(double beta, Rng& rng, const SampleOutput& out) const;

  // Sets p = (|td_errors[k]| + eps)^alpha for each ids[k] still stored and returns how many
  // were updated; ids whose slot has been overwritten are skipped. A repeated id takes its
  // last value. All or nothing: InvalidArgument (and no change) on different span sizes, an id
  // never issued, or a non-finite TD error or priority. O(B * log capacity).
  absl::StatusOr<size_t> UpdatePriorities(std::span<const ItemId> ids,
                                          std::span<const float> td_errors);

  // Writes the rows, ids and priorities to `path` atomically (io::AtomicFileWriter: temp
  // file, fsync, rename, fsync of the directory). O(size * row_width); blocks the owner
  // thread meanwhile.
  // The file format is described in replay_checkpoint.cc.
  absl::Status Save(const std::string& path) const;

  // Replaces the contents with a file written by Save(). The file must match this store's
  // capacity, row_width and alpha (FailedPrecondition otherwise). A missing file is NotFound,
  // a foreign one (magic, or a version whose checksum holds) InvalidArgument, a cut, padded or
  // corrupted one (size, checksum, inconsistent contents) DataLoss "'<path>' is damaged: ...";
  // a header mismatch is believed only when the checksum holds, else it is damage. On any
  // error the store is left empty. Ids
  // continue from the saved total_inserts(); ids sampled before Load() mean nothing after it.
  // O(file size).
  absl::Status Load(const std::string& path);

  const ReplayConfig& config() const { return config_; }
  size_t capacity() const { return config_.capacity; }
  size_t row_width() const { return row_width_; }
  // Items stored: min(total_inserts(), capacity()).
  size_t size() const { return size_; }
  // Rows ever inserted; the next insert gets this id.
  uint64_t total_inserts() const { return total_inserts_; }
  // Sum and maximum of stored priorities. O(1).
  double TotalPriority() const { return tree_.Total(); }
  double MaxPriority() const { return tree_.Max(); }

  // Whether item `id` is still stored (not yet overwritten). O(1).
  bool Contains(ItemId id) const;
  // The stored priority p and row of item `id`; Contains(id) (CHECKed). O(1).
  double Priority(ItemId id) const;
  std::span<const float> Row(ItemId id) const;

 private:
  static constexpr ItemId kNoItem = ~ItemId{0};

  PrioritizedReplay(const ReplayConfig& config, size_t row_width);
  // p = (|td_error| + eps)^alpha; not finite when td_error is not or the power overflows.
  double PriorityOf(float td_error) const;
  size_t SlotOf(ItemId id) const { return static_cast<size_t>(id % config_.capacity); }
  void Reset();
  absl::Status LoadInto(const std::string& path);

  ReplayConfig config_;
  size_t row_width_;
  std::unique_ptr<float[]> rows_;       // capacity * row_width, slot s at s * row_width
  std::unique_ptr<ItemId[]> slot_ids_;  // id held by each slot, kNoItem when empty
  SumTree tree_;
  size_t size_ = 0;
  size_t next_slot_ = 0;  // total_inserts_ % capacity
  uint64_t total_inserts_ = 0;
};

}  // namespace ubsrl::replay

#endif  // UBSRL_SERVER_REPLAY_PRIORITIZED_REPLAY_H_

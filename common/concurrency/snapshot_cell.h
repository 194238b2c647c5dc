// SnapshotCell<T>: the newest immutable, versioned snapshot (parameters), written by one
// publisher and read by many threads. A reader always gets the newest snapshot, never a
// backlog of old ones; version() answers "anything newer than v?" without touching it.
//
// Why not std::atomic<std::shared_ptr<const T>>: in GCC 12's libstdc++ it is not lock-free
// (is_always_lock_free and is_lock_free() are false: a spin lock in the low bit of the
// control-block pointer, so a reader preempted inside load() stalls the publisher), and its
// load() releases that lock with a relaxed store, which ThreadSanitizer reports as a data
// race (google/sanitizers#1558). Instead, split reference counting on one 64-bit word:
//
//   word_ = [16-bit borrow count | 48-bit Node*], std::atomic<uint64_t> (always lock-free).
//
// Load() borrows the current node with one fetch_add on word_ (that keeps the node alive),
// copies the node's shared_ptr, and returns the borrow by a CAS that decrements the count,
// as long as word_ still points at that node. Publish() swaps in a new node with one
// exchange; the borrows it swapped out become references of the old node (refs += borrows),
// and each of those readers, its CAS failing, drops its reference (refs -= 1) instead.
// Whoever brings refs to 0 deletes the node, so refs starts at 0: the cell's own reference
// is implied while the node is installed, and refs can reach 0 only once all are counted.
//
// Contract:
// - Publish: one publisher thread at a time (not checked); versions rise strictly (CHECK).
// - Load, version: any number of threads, concurrently with Publish.
// - Publish is wait-free (exchange + fetch_add, plus one small allocation, and the old
//   snapshot's destructor when no reader holds it). Load is lock-free: its only retry is
//   the CAS that returns the borrow, and it fails only when another reader borrowed or
//   returned in between. Readers never block the publisher, nor one another for long.
// - The snapshot is destroyed by whichever thread drops the last shared_ptr to it.
// - At most 65535 loads at the same moment (the borrow field); pointers fit in 48 bits on
//   x86-64 Linux (CHECKed in Publish).
#ifndef UBSRL_COMMON_CONCURRENCY_SNAPSHOT_CELL_H_
#define UBSRL_COMMON_CONCURRENCY_SNAPSHOT_CELL_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <utility>

#include "common/check.h"
#include "common/concurrency/cache_line.h"

namespace ubsrl::concurrency {

template <typename T>
class SnapshotCell {
 public:
  // Empty: Load() returns nullptr and version() 0 until the first Publish.
  SnapshotCell() = default;

  // No thread may use the cell any more.
  ~SnapshotCell() {
    const uint64_t word = word_.load(std::memory_order_acquire);
    UBSRL_CHECK(BorrowsOf(word) == 0, "SnapshotCell destroyed during a Load");
    delete NodeOf(word);
  }

  SnapshotCell(const SnapshotCell&) = delete;
  SnapshotCell& operator=(const SnapshotCell&) = delete;

  // Makes `snapshot` the one Load() returns. `snapshot` must not be null and `version` must
  // be greater than version() (so the first is >= 1); both CHECKed. One publisher thread.
  void Publish(std::shared_ptr<const T> snapshot, uint64_t version) {
    UBSRL_CHECK(snapshot != nullptr, "SnapshotCell::Publish of a null snapshot");
    // relaxed: only this thread writes version_.
    UBSRL_CHECK(version > version_.load(std::memory_order_relaxed),
                "SnapshotCell versions must rise strictly");
    auto* node = new Node{std::move(snapshot)};
    const auto bits = reinterpret_cast<uintptr_t>(node);
    UBSRL_CHECK((bits & ~kPointerMask) == 0, "SnapshotCell: pointer wider than 48 bits");
    // acq_rel: release publishes the new node to readers' fetch_add; acquire pairs with
    // every reader's returning CAS (release) on word_, so their reads of the old node happen
    // before this thread may delete it.
    const uint64_t old = word_.exchange(bits, std::memory_order_acq_rel);
    // release: pairs with version()'s acquire: a thread that reads `version` and then calls
    // Load() gets this snapshot or a newer one.
    version_.store(version, std::memory_order_release);
    if (Node* old_node = NodeOf(old)) Unref(old_node, static_cast<int64_t>(BorrowsOf(old)));
  }

  // The newest snapshot (nullptr before the first Publish). Any thread.
  std::shared_ptr<const T> Load() const {
    // acquire: pairs with Publish's exchange: the node and its shared_ptr are built.
    const uint64_t borrowed = word_.fetch_add(kOneBorrow, std::memory_order_acquire) + kOneBorrow;
    Node* node = NodeOf(borrowed);  // nullptr before the first Publish
    std::shared_ptr<const T> snapshot = node != nullptr ? node->snapshot : nullptr;
    uint64_t expected = borrowed;
    while (NodeOf(expected) == node) {
      // release: the copy above happens before whoever deletes the node. relaxed on failure:
      // the loop only reads the pointer field of `expected`.
      if (word_.compare_exchange_weak(expected, expected - kOneBorrow, std::memory_order_release,
                                      std::memory_order_relaxed)) {
        return snapshot;
      }
    }
    // Publish swapped the node out and turned this borrow into a reference: drop it. (Borrows
    // of the empty cell it ignores.)
    if (node != nullptr) Unref(node, -1);
    return snapshot;
  }

  // The version of the newest Publish (0 before the first), without touching the snapshot.
  // It may trail Load() by a moment, never lead it. Any thread.
  uint64_t version() const {
    // acquire: pairs with Publish's release store (see there).
    return version_.load(std::memory_order_acquire);
  }

 private:
  struct Node {
    std::shared_ptr<const T> snapshot;
    // Outstanding references minus the ones already dropped (see the header comment).
    std::atomic<int64_t> refs{0};
  };

  static_assert(std::atomic<uint64_t>::is_always_lock_free);
  static constexpr int kPointerBits = 48;
  static constexpr uint64_t kPointerMask = (uint64_t{1} << kPointerBits) - 1;
  static constexpr uint64_t kOneBorrow = uint64_t{1} << kPointerBits;

  static Node* NodeOf(uint64_t word) { return reinterpret_cast<Node*>(word & kPointerMask); }
  static uint64_t BorrowsOf(uint64_t word) { return word >> kPointerBits; }

  static void Unref(Node* node, int64_t delta) {
    // acq_rel: every reference holder's reads of the node happen before the delete by the
    // one that brings the count to zero.
    if (node->refs.fetch_add(delta, std::memory_order_acq_rel) + delta == 0) delete node;
  }

  // RMW by every Load; its own line, so version() polls do not contend with it.
  alignas(internal::kCacheLineSize) mutable std::atomic<uint64_t> word_{0};
  alignas(internal::kCacheLineSize) std::atomic<uint64_t> version_{0};
};

}  // namespace ubsrl::concurrency

#endif  // UBSRL_COMMON_CONCURRENCY_SNAPSHOT_CELL_H_

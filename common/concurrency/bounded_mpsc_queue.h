// BoundedMpscQueue<T>: a fixed-capacity FIFO from many producer threads to one consumer
// thread, without locks: the learner's ingest queue (gRPC reactors push batches, the
// learner thread pops them). A full queue refuses the push at once; the reactor then stops
// reading its stream, and gRPC flow control carries the back-pressure to the actor.
//
// Design: D. Vyukov's bounded MPMC ring ("Bounded MPMC queue", 1024cores.net): each slot
// has a sequence number saying whose turn it is; producers claim a position with one CAS on
// the tail; with a single consumer the pop side needs no CAS. Close() sets the top bit of
// the tail, so no position can be claimed after it and the consumer knows when it has seen
// the last item (Drained()).
//
// Contract:
// - TryPush, Close, closed, capacity and SizeApprox: any thread. TryPop, Drained and
//   WaitForItem: the one consumer thread only (not checked). NotifyConsumer: any thread.
// - Every operation is O(1) and allocates nothing; the ring is allocated by the constructor.
//   TryPush and TryPop are lock-free (TryPop is wait-free); neither ever blocks.
// - FIFO in the order producers claimed positions, so per producer. An item whose producer
//   has claimed its position but not yet written it holds back the items behind it.
// - T must be nothrow move-constructible (std::unique_ptr<Batch> is).
//
// Waiting (WaitForItem): an eventcount on a 32-bit futex word, no spinning. The consumer
// announces that it will sleep, re-checks the head slot, then sleeps in FUTEX_WAIT with the
// remaining timeout. A producer's publishing store and its load of the announcement are
// seq_cst, which forbids the lost wakeup (each side sees the other's store). Cost: the
// publishing store is an xchg instead of a mov (about 20 cycles on x86-64) plus one load of
// a read-mostly line per push; a FUTEX_WAKE syscall only when the consumer sleeps, and then
// by one producer only.
//
// Padding: the tail (CAS by producers), the head (consumer) and the wake word each own a
// 64-byte line, apart from the read-only fields. Slots are not padded: neighbouring slots
// share lines, as in Vyukov's design; padding them would cost 64 bytes a slot.
#ifndef UBSRL_COMMON_CONCURRENCY_BOUNDED_MPSC_QUEUE_H_
#define UBSRL_COMMON_CONCURRENCY_BOUNDED_MPSC_QUEUE_H_

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <optional>
#include <type_traits>
#include <utility>

#include "common/check.h"
#include "common/concurrency/cache_line.h"
#include "common/concurrency/futex.h"

namespace ubsrl::concurrency {

template <typename T>
class BoundedMpscQueue {
  static_assert(std::is_nothrow_move_constructible_v<T>, "a move that throws would lose items");

 public:
  // Capacity: `min_capacity` rounded up to a power of two, at least 2 (the ring needs two
  // slots to tell "written" from "free" apart).
  explicit BoundedMpscQueue(size_t min_capacity)
      : capacity_(RoundUpCapacity(min_capacity)),
        mask_(capacity_ - 1),
        slots_(std::make_unique<Slot[]>(capacity_)) {
    for (size_t i = 0; i < capacity_; ++i) slots_[i].seq.store(i, std::memory_order_relaxed);
  }

  // No thread may use the queue any more; the items still in it are destroyed.
  ~BoundedMpscQueue() {
    const uint64_t tail = tail_.load(std::memory_order_acquire) & ~kClosedBit;
    for (uint64_t pos = head_.load(std::memory_order_relaxed); pos != tail; ++pos) {
      Slot& slot = slots_[pos & mask_];
      UBSRL_CHECK(slot.seq.load(std::memory_order_acquire) == pos + 1,
                  "BoundedMpscQueue destroyed during a push");
      slot.item()->~T();
    }
  }

  BoundedMpscQueue(const BoundedMpscQueue&) = delete;
  BoundedMpscQueue& operator=(const BoundedMpscQueue&) = delete;

  size_t capacity() const { return capacity_; }

  // Appends `item` and returns true, or returns false when the queue is full or closed.
  // Moves from `item` only when it returns true: after false the caller still owns it.
  bool TryPush(T&& item) {
    // relaxed: the position is only a guess until the CAS; the slot's seq carries the data.
    uint64_t tail = tail_.load(std::memory_order_relaxed);
    for (;;) {
      if (tail & kClosedBit) return false;
      Slot& slot = slots_[tail & mask_];
      // acquire: pairs with TryPop's release of this slot, so the consumer's move out of and
      // destruction of the last lap's item happen before this producer builds here.
      const uint64_t seq = slot.seq.load(std::memory_order_acquire);
      const auto turn = static_cast<int64_t>(seq - tail);
      if (turn == 0) {
        // relaxed: claiming the position orders nothing; on failure `tail` is reloaded.
        if (tail_.compare_exchange_weak(tail, tail + 1, std::memory_order_relaxed)) {
          ::new (static_cast<void*>(slot.storage)) T(std::move(item));
          // seq_cst: publishes the item to the consumer (its acquire load), and as the first
          // half of the eventcount's store-load pair it comes before the load of sleeping_.
          slot.seq.store(tail + 1, std::memory_order_seq_cst);
          WakeConsumerIfSleeping();
          return true;
        }
      } else if (turn < 0) {
        return false;  // full: the slot still holds the item from one lap ago
      } else {
        tail = tail_.load(std::memory_order_relaxed);  // another producer took `tail`
      }
    }
  }

  // The oldest item, or nullopt when there is none yet. Consumer thread only.
  std::optional<T> TryPop() {
    const uint64_t head = head_.load(std::memory_order_relaxed);  // written by this thread only
    Slot& slot = slots_[head & mask_];
    // acquire: pairs with TryPush's publishing store; the item's bytes are visible after it.
    if (slot.seq.load(std::memory_order_acquire) != head + 1) return std::nullopt;
    T* item = slot.item();
    std::optional<T> popped(std::move(*item));
    item->~T();
    // release: the move and the destruction above happen before the next lap's producer
    // (its acquire load of seq) constructs in this slot.
    slot.seq.store(head + capacity_, std::memory_order_release);
    // release: pairs with SizeApprox's acquire, which then reads a tail >= this head.
    head_.store(head + 1, std::memory_order_release);
    return popped;
  }

  // Items pushed (or being pushed) and not yet popped, in [0, capacity()]; exact only on the
  // consumer thread with no push in flight.
  size_t SizeApprox() const {
    // acquire (head before tail): pairs with TryPop's release, so the tail read here is at
    // least the one the head passed: the difference cannot go negative.
    const uint64_t head = head_.load(std::memory_order_acquire);
    const uint64_t tail = tail_.load(std::memory_order_relaxed) & ~kClosedBit;
    return static_cast<size_t>(std::min<uint64_t>(tail - head, capacity_));
  }

  // From now on every TryPush fails; the items already accepted stay for the consumer to
  // drain, and a sleeping consumer wakes. Idempotent.
  void Close() {
    // seq_cst: a CAS that claims a position either precedes this in tail_'s modification
    // order (its item counts) or fails and sees the bit; seq_cst also makes this the first
    // half of the store-load pair with the consumer's announcement, as a publish is.
    tail_.fetch_or(kClosedBit, std::memory_order_seq_cst);
    WakeConsumerIfSleeping();
  }

  // acquire: what the closing thread wrote before Close() is visible after true.
  bool closed() const { return (tail_.load(std::memory_order_acquire) & kClosedBit) != 0; }

  // Closed, and every accepted item has been popped: the consumer may stop. Consumer only.
  bool Drained() const {
    // After Close() the tail is final, so the comparison is exact. seq_cst: acquire as in
    // closed(), and the second half of WaitForItem's store-load pair with Close().
    const uint64_t tail = tail_.load(std::memory_order_seq_cst);
    return (tail & kClosedBit) != 0 &&
           (tail & ~kClosedBit) == head_.load(std::memory_order_relaxed);
  }

  // Sleeps until TryPop() can return an item (true), or returns false when `timeout` has
  // passed, when NotifyConsumer() was called since the last return, or when the queue is
  // Drained(). Does not spin: the thread sleeps in the kernel. Consumer thread only.
  bool WaitForItem(std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + std::min(timeout, kMaxTimeout);
    for (;;) {
      if (HeadReady()) return true;
      // acquire: the notifier's writes before NotifyConsumer() are visible to the caller.
      if (notified_.exchange(false, std::memory_order_acquire)) return false;
      if (Drained()) return false;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return false;
      // seq_cst store then seq_cst loads: the consumer's half of the store-load pair. A
      // producer that published before this store is seen by the re-check below; one that
      // publishes after it sees kSleeping and wakes us.
      sleeping_.store(kSleeping, std::memory_order_seq_cst);
      if (!HeadReady() && !notified_.load(std::memory_order_seq_cst) && !Drained()) {
        internal::FutexWait(sleeping_, kSleeping, left);
      }
      // relaxed: only this thread acts on kAwake; a producer's exchange may have set it too.
      sleeping_.store(kAwake, std::memory_order_relaxed);
    }
  }

  // Makes the consumer's current or next WaitForItem return (false if there is no item): for
  // shutdown while producers are still open. Any thread.
  void NotifyConsumer() {
    // seq_cst: the first half of the store-load pair, as a publish is.
    notified_.store(true, std::memory_order_seq_cst);
    WakeConsumerIfSleeping();
  }

 private:
  static constexpr uint64_t kClosedBit = uint64_t{1} << 63;
  static constexpr uint32_t kAwake = 0;
  static constexpr uint32_t kSleeping = 1;
  // Keeps steady_clock::now() + timeout from overflowing (nanoseconds::max() = forever).
  static constexpr std::chrono::nanoseconds kMaxTimeout = std::chrono::hours(24 * 365);

  struct Slot {
    // == position: free for the producer of that position; == position + 1: holds its item.
    std::atomic<uint64_t> seq{0};
    alignas(T) std::byte storage[sizeof(T)];

    T* item() { return std::launder(reinterpret_cast<T*>(storage)); }
  };

  static size_t RoundUpCapacity(size_t min_capacity) {
    UBSRL_CHECK(min_capacity >= 1 && min_capacity <= (size_t{1} << 40),
                "BoundedMpscQueue capacity must be in [1, 2^40]");
    return std::bit_ceil(std::max<size_t>(min_capacity, 2));
  }

  bool HeadReady() const {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    // seq_cst: the second half of the consumer's store-load pair in WaitForItem.
    return slots_[head & mask_].seq.load(std::memory_order_seq_cst) == head + 1;
  }

  void WakeConsumerIfSleeping() {
    // seq_cst load: the second half of the caller's store-load pair. The exchange lets one
    // producer only make the syscall for each sleep.
    if (sleeping_.load(std::memory_order_seq_cst) == kSleeping &&
        sleeping_.exchange(kAwake, std::memory_order_seq_cst) == kSleeping) {
      internal::FutexWakeOne(sleeping_);
    }
  }

  // Read-only after construction.
  const size_t capacity_;
  const uint64_t mask_;
  const std::unique_ptr<Slot[]> slots_;

  // Next position to claim, plus kClosedBit. CAS by every producer.
  alignas(internal::kCacheLineSize) std::atomic<uint64_t> tail_{0};
  // Next position to pop. Written by the consumer, read by SizeApprox.
  alignas(internal::kCacheLineSize) std::atomic<uint64_t> head_{0};
  // The eventcount: the futex word and the sticky NotifyConsumer flag. Read by every push,
  // written only around a sleep.
  alignas(internal::kCacheLineSize) std::atomic<uint32_t> sleeping_{kAwake};
  std::atomic<bool> notified_{false};
  // (sizeof is a multiple of the 64-byte alignment: nothing after the object shares the
  // wake word's line.)
};

}  // namespace ubsrl::concurrency

#endif  // UBSRL_COMMON_CONCURRENCY_BOUNDED_MPSC_QUEUE_H_

// BoundedMpscQueue: FIFO, a full or closed queue refuses a push and leaves the item with
// the caller, Close() lets the consumer drain, WaitForItem sleeps and wakes, and under
// stress (4 producers, 64 slots, a slow consumer) nothing is lost, duplicated or reordered
// per producer while the "full" path is taken.
#include "common/concurrency/bounded_mpsc_queue.h"

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

namespace ubsrl::concurrency {
namespace {

using std::chrono::steady_clock;
using namespace std::chrono_literals;

TEST_CASE("BoundedMpscQueue rounds its capacity up to a power of two, at least 2", "[mpsc]") {
  CHECK(BoundedMpscQueue<int>(1).capacity() == 2);
  CHECK(BoundedMpscQueue<int>(2).capacity() == 2);
  CHECK(BoundedMpscQueue<int>(3).capacity() == 4);
  CHECK(BoundedMpscQueue<int>(64).capacity() == 64);
  CHECK(BoundedMpscQueue<int>(65).capacity() == 128);
  CHECK(BoundedMpscQueue<int>(1000).capacity() == 1024);
}

TEST_CASE("BoundedMpscQueue pops in FIFO order, lap after lap, and refuses when full", "[mpsc]") {
  BoundedMpscQueue<int> queue(4);
  CHECK(queue.SizeApprox() == 0);
  CHECK_FALSE(queue.TryPop().has_value());
  int next_in = 0;
  int next_out = 0;
  for (int lap = 0; lap < 10; ++lap) {
    for (int i = 0; i < 4; ++i) REQUIRE(queue.TryPush(int{next_in++}));
    CHECK(queue.SizeApprox() == 4);
    CHECK_FALSE(queue.TryPush(int{-1}));
    for (int i = 0; i < 3; ++i) {
      std::optional<int> item = queue.TryPop();
      REQUIRE(item.has_value());
      CHECK(*item == next_out++);
    }
    CHECK(queue.SizeApprox() == 1);
    std::optional<int> last = queue.TryPop();
    REQUIRE(last.has_value());
    CHECK(*last == next_out++);
    CHECK_FALSE(queue.TryPop().has_value());
  }
  CHECK(queue.SizeApprox() == 0);
}

TEST_CASE("BoundedMpscQueue leaves a refused item with the caller", "[mpsc]") {
  BoundedMpscQueue<std::unique_ptr<int>> queue(2);
  REQUIRE(queue.TryPush(std::make_unique<int>(1)));
  REQUIRE(queue.TryPush(std::make_unique<int>(2)));
  auto item = std::make_unique<int>(3);
  CHECK_FALSE(queue.TryPush(std::move(item)));  // full
  REQUIRE(item != nullptr);                     // not moved from
  CHECK(*item == 3);
  CHECK(*queue.TryPop().value() == 1);
  CHECK(queue.TryPush(std::move(item)));
  CHECK(item == nullptr);  // accepted: moved into the queue
  CHECK(*queue.TryPop().value() == 2);
  CHECK(*queue.TryPop().value() == 3);

  queue.Close();
  auto late = std::make_unique<int>(4);
  CHECK_FALSE(queue.TryPush(std::move(late)));  // closed
  REQUIRE(late != nullptr);
  CHECK(*late == 4);
}

TEST_CASE("BoundedMpscQueue after Close refuses pushes and lets the consumer drain", "[mpsc]") {
  BoundedMpscQueue<int> queue(8);
  REQUIRE(queue.TryPush(1));
  REQUIRE(queue.TryPush(2));
  CHECK_FALSE(queue.closed());
  queue.Close();
  queue.Close();  // idempotent
  CHECK(queue.closed());
  CHECK_FALSE(queue.TryPush(3));
  CHECK(queue.SizeApprox() == 2);
  CHECK_FALSE(queue.Drained());
  CHECK(queue.WaitForItem(10s));  // an item is there
  CHECK(queue.TryPop().value() == 1);
  CHECK(queue.TryPop().value() == 2);
  CHECK_FALSE(queue.TryPop().has_value());
  CHECK(queue.Drained());
  const auto start = steady_clock::now();
  CHECK_FALSE(queue.WaitForItem(20s));  // drained: returns at once
  CHECK(steady_clock::now() - start < 10s);
}

TEST_CASE("BoundedMpscQueue destroys popped items and, with itself, the ones left", "[mpsc]") {
  auto token = std::make_shared<int>(0);
  {
    BoundedMpscQueue<std::shared_ptr<int>> queue(4);
    for (int i = 0; i < 3; ++i) REQUIRE(queue.TryPush(std::shared_ptr<int>(token)));
    CHECK(token.use_count() == 4);
    queue.TryPop();  // popped and dropped: the slot keeps no copy
    CHECK(token.use_count() == 3);
  }
  CHECK(token.use_count() == 1);
}

TEST_CASE("BoundedMpscQueue WaitForItem times out when empty", "[mpsc][wait]") {
  BoundedMpscQueue<int> queue(8);
  const auto start = steady_clock::now();
  CHECK_FALSE(queue.WaitForItem(50ms));
  const auto elapsed = steady_clock::now() - start;
  CHECK(elapsed >= 50ms);  // it sleeps out its timeout
  CHECK(elapsed < 10s);
  CHECK_FALSE(queue.WaitForItem(0ns));
  CHECK_FALSE(queue.WaitForItem(-1s));
}

// Runs `action` on another thread 50 ms from now while this one sits in WaitForItem(60 s),
// and returns what that returned. A lost wakeup would sleep the full 60 s (CHECKed < 30 s).
bool WaitForItemWhile(BoundedMpscQueue<int>& queue, const std::function<void()>& action) {
  const auto start = steady_clock::now();
  std::thread other([&] {
    std::this_thread::sleep_for(50ms);
    action();
  });
  const bool got_item = queue.WaitForItem(60s);
  other.join();
  CHECK(steady_clock::now() - start < 30s);
  return got_item;
}

TEST_CASE("BoundedMpscQueue WaitForItem wakes on a push", "[mpsc][wait]") {
  BoundedMpscQueue<int> queue(8);
  CHECK(WaitForItemWhile(queue, [&] { queue.TryPush(7); }));
  CHECK(queue.TryPop().value() == 7);
}

TEST_CASE("BoundedMpscQueue WaitForItem loses no wakeup, round after round", "[mpsc][wait]") {
  // The consumer sleeps or finds the item already there, in every interleaving the rounds
  // produce; a lost wakeup shows as a WaitForItem that returns false after its 10 s.
  constexpr int kRounds = 2000;
  BoundedMpscQueue<int> queue(4);
  std::thread producer([&] {
    for (int i = 0; i < kRounds; ++i) {
      if (i % 2 == 0) std::this_thread::sleep_for(std::chrono::microseconds(20 + i % 7 * 10));
      while (!queue.TryPush(int{i})) std::this_thread::yield();
    }
  });
  int received = 0;
  int out_of_order = 0;
  int timeouts = 0;
  while (received < kRounds && timeouts == 0) {
    if (std::optional<int> item = queue.TryPop()) {
      out_of_order += *item != received;
      ++received;
    } else if (!queue.WaitForItem(10s)) {
      ++timeouts;
    }
  }
  producer.join();
  CHECK(timeouts == 0);
  CHECK(received == kRounds);
  CHECK(out_of_order == 0);
}

TEST_CASE("BoundedMpscQueue NotifyConsumer wakes the consumer and is remembered", "[mpsc][wait]") {
  BoundedMpscQueue<int> queue(8);
  const auto start = steady_clock::now();
  queue.NotifyConsumer();  // before the wait: the next WaitForItem returns at once
  CHECK_FALSE(queue.WaitForItem(20s));
  CHECK(steady_clock::now() - start < 10s);
  CHECK_FALSE(queue.WaitForItem(20ms));  // consumed: this one times out

  CHECK_FALSE(WaitForItemWhile(queue, [&] { queue.NotifyConsumer(); }));
  CHECK_FALSE(queue.closed());
}

TEST_CASE("BoundedMpscQueue Close wakes a waiting consumer", "[mpsc][wait]") {
  BoundedMpscQueue<int> queue(8);
  CHECK_FALSE(WaitForItemWhile(queue, [&] { queue.Close(); }));
  CHECK(queue.Drained());
}

// Items of the stress tests: producer index in the high half, its sequence number below.
uint64_t Item(uint64_t producer, uint64_t seq) { return producer << 32 | seq; }

TEST_CASE("BoundedMpscQueue stress: 4 producers, 64 slots, a slow consumer", "[mpsc][stress]") {
  constexpr int kProducers = 4;
  constexpr uint32_t kPerProducer = 200'000;
  BoundedMpscQueue<uint64_t> queue(64);
  std::atomic<bool> refused_once{false};
  std::atomic<uint64_t> refusals{0};
  std::vector<std::thread> producers;
  for (int p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      uint64_t full = 0;
      for (uint32_t i = 0; i < kPerProducer; ++i) {
        uint64_t item = Item(p, i);
        while (!queue.TryPush(std::move(item))) {
          if (queue.closed()) return;  // the consumer gave up
          if (full++ == 0) refused_once.store(true, std::memory_order_relaxed);
          std::this_thread::yield();
        }
      }
      refusals.fetch_add(full, std::memory_order_relaxed);
    });
  }
  // Slow start: consume nothing until a producer has been refused, so the back-pressure path
  // is taken by construction rather than by timing.
  const auto give_up = steady_clock::now() + 20s;
  while (!refused_once.load(std::memory_order_relaxed) && steady_clock::now() < give_up) {
    std::this_thread::sleep_for(1ms);
  }
  std::vector<uint32_t> next(kProducers, 0);
  uint64_t received = 0;
  uint64_t out_of_order = 0;
  uint64_t bad_producer = 0;
  int timeouts = 0;
  while (received < uint64_t{kProducers} * kPerProducer) {
    std::optional<uint64_t> item = queue.TryPop();
    if (!item) {
      if (!queue.WaitForItem(10s)) {
        ++timeouts;
        break;
      }
      continue;
    }
    ++received;
    const uint64_t p = *item >> 32;
    const auto seq = static_cast<uint32_t>(*item);
    if (p >= kProducers) {
      ++bad_producer;
      continue;
    }
    out_of_order += seq != next[p];  // a loss, a duplicate or a reordering
    next[p] = seq + 1;
    if (received % 512 == 0) std::this_thread::yield();  // stay the slow side
  }
  if (timeouts != 0) queue.Close();  // lets the producers stop
  for (std::thread& t : producers) t.join();
  CHECK(timeouts == 0);
  CHECK(bad_producer == 0);
  CHECK(out_of_order == 0);
  for (int p = 0; p < kProducers; ++p) CHECK(next[p] == kPerProducer);
  CHECK_FALSE(queue.TryPop().has_value());
  CHECK(queue.SizeApprox() == 0);
  INFO("pushes refused as full: " << refusals.load());
  CHECK(refusals.load() > 0);
}

TEST_CASE("BoundedMpscQueue stress: Close during pushes loses no accepted item", "[mpsc][stress]") {
  constexpr int kProducers = 4;
  constexpr uint64_t kCloseAfter = 50'000;
  BoundedMpscQueue<uint64_t> queue(64);
  std::vector<uint32_t> accepted(kProducers, 0);  // each written by its producer, read after join
  std::vector<std::thread> producers;
  for (int p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      uint32_t i = 0;
      for (;;) {
        uint64_t item = Item(p, i);
        if (queue.TryPush(std::move(item))) {
          ++i;
        } else if (queue.closed()) {
          break;
        } else {
          std::this_thread::yield();
        }
      }
      accepted[p] = i;
    });
  }
  std::vector<uint32_t> next(kProducers, 0);
  uint64_t received = 0;
  uint64_t out_of_order = 0;
  int timeouts = 0;
  for (;;) {
    if (std::optional<uint64_t> item = queue.TryPop()) {
      const auto p = static_cast<size_t>(*item >> 32);
      const auto seq = static_cast<uint32_t>(*item);
      out_of_order += p >= next.size() || seq != next[p];
      if (p < next.size()) next[p] = seq + 1;
      if (++received == kCloseAfter) queue.Close();
    } else if (queue.Drained()) {
      break;
    } else if (!queue.WaitForItem(10s)) {
      ++timeouts;
      queue.Close();  // give up: drain what is there and stop
    }
  }
  for (std::thread& t : producers) t.join();
  CHECK(timeouts == 0);
  CHECK(received >= kCloseAfter);
  CHECK(out_of_order == 0);
  for (int p = 0; p < kProducers; ++p) CHECK(next[p] == accepted[p]);
}

}  // namespace
}  // namespace ubsrl::concurrency

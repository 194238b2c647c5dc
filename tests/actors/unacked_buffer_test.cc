#include "actors/unacked_buffer.h"

#include <catch2/catch.hpp>
#include <vector>

namespace ubsrl::actor {
namespace {

// A batch of `count` rows with `sequence`, from `pool`.
std::unique_ptr<v1::ActorMessage> Batch(BatchPool& pool, uint64_t sequence, int count = 10) {
  std::unique_ptr<v1::ActorMessage> m = pool.Take();
  m->mutable_batch()->set_sequence(sequence);
  m->mutable_batch()->set_count(count);
  return m;
}

// The sequences NextUnsent/MarkSent yield until none is left.
std::vector<uint64_t> SendAll(UnackedBuffer& buffer) {
  std::vector<uint64_t> sent;
  while (const v1::ActorMessage* m = buffer.NextUnsent()) {
    sent.push_back(m->batch().sequence());
    buffer.MarkSent();
  }
  return sent;
}

TEST_CASE("UnackedBuffer acks are cumulative", "[actors][unacked_buffer]") {
  BatchPool pool(1, 1, 8);
  UnackedBuffer buffer(4, &pool);
  for (uint64_t s = 1; s <= 4; ++s) CHECK(buffer.Push(Batch(pool, s)) == 0);
  CHECK(buffer.full());
  CHECK(buffer.AckThrough(0) == 0);
  CHECK(buffer.AckThrough(2) == 2);
  CHECK(buffer.size() == 2);
  CHECK(buffer.AckThrough(2) == 0);  // a repeated ack forgets nothing more
  CHECK(buffer.AckThrough(1) == 0);  // nor does an older one
  CHECK(buffer.AckThrough(100) == 2);
  CHECK(buffer.empty());
  CHECK(buffer.last_sequence() == 4);
}

TEST_CASE("UnackedBuffer sends each batch once per stream, oldest first",
          "[actors][unacked_buffer]") {
  BatchPool pool(1, 1, 8);
  UnackedBuffer buffer(4, &pool);
  buffer.Push(Batch(pool, 1));
  buffer.Push(Batch(pool, 2));
  CHECK(SendAll(buffer) == std::vector<uint64_t>{1, 2});
  CHECK(buffer.NextUnsent() == nullptr);
  buffer.Push(Batch(pool, 3));
  CHECK(buffer.unsent() == 1);
  buffer.AckThrough(1);  // acking sent batches keeps the unsent one unsent
  CHECK(SendAll(buffer) == std::vector<uint64_t>{3});
}

TEST_CASE("UnackedBuffer resends what the learner does not hold, in order, after a reconnect",
          "[actors][unacked_buffer]") {
  BatchPool pool(1, 1, 8);
  UnackedBuffer buffer(6, &pool);
  for (uint64_t s = 1; s <= 5; ++s) buffer.Push(Batch(pool, s));
  CHECK(SendAll(buffer) == std::vector<uint64_t>{1, 2, 3, 4, 5});
  buffer.AckThrough(1);
  // The stream fails; the new Experiment says the learner holds 1..3.
  buffer.AckThrough(3);
  buffer.MarkAllUnsent();
  buffer.Push(Batch(pool, 6));  // stepped while disconnected
  CHECK(SendAll(buffer) == std::vector<uint64_t>{4, 5, 6});
}

TEST_CASE("UnackedBuffer drops the oldest batch when pushed full, and counts it",
          "[actors][unacked_buffer]") {
  BatchPool pool(1, 1, 8);
  UnackedBuffer buffer(3, &pool);
  buffer.Push(Batch(pool, 1, 10));
  buffer.Push(Batch(pool, 2, 20));
  buffer.Push(Batch(pool, 3, 30));
  CHECK(SendAll(buffer).size() == 3);
  CHECK(buffer.Push(Batch(pool, 4, 40)) == 10);
  CHECK(buffer.Push(Batch(pool, 5, 50)) == 20);
  CHECK(buffer.size() == 3);
  CHECK(buffer.dropped_batches() == 2);
  CHECK(buffer.dropped_transitions() == 30);
  // 3 was sent on the old stream, 4 and 5 were not.
  CHECK(SendAll(buffer) == std::vector<uint64_t>{4, 5});
  buffer.MarkAllUnsent();
  CHECK(SendAll(buffer) == std::vector<uint64_t>{3, 4, 5});
  // Dropped batches went back to the pool: batch 5 reused batch 1's message, and batch 2's
  // is free for the next one.
  CHECK(pool.made() == 4);
  std::unique_ptr<v1::ActorMessage> reused = pool.Take();
  CHECK(pool.made() == 4);
  CHECK(reused->batch().sequence() == 0);  // cleared
}

TEST_CASE("UnackedBuffer wraps around its ring", "[actors][unacked_buffer]") {
  BatchPool pool(1, 1, 4);
  UnackedBuffer buffer(3, &pool);
  uint64_t next = 1;
  for (int round = 0; round < 10; ++round) {
    buffer.Push(Batch(pool, next++));
    buffer.Push(Batch(pool, next++));
    const std::vector<uint64_t> sent = SendAll(buffer);
    REQUIRE(sent == std::vector<uint64_t>{next - 2, next - 1});
    CHECK(buffer.AckThrough(next - 1) == 2);
  }
  CHECK(pool.made() <= 3);
}

}  // namespace
}  // namespace ubsrl::actor
